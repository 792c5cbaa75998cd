"""Locating what the tests need: the package (this checkout), the library
(``$MESHSEQ_LIBRARY``, else ``target/release/libmeshseq.so``), the CLI
(``$MESHSEQ_CLI``, else ``target/release/meshseq``) and the shared data
(``$MESHSEQ_DATA_DIR``, else ``../shared/data`` beside the repository).
Under ``CI=true`` a missing piece is a failure, never a skip."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(REPO / "bindings" / "python"))

LIBRARY = Path(os.environ.get("MESHSEQ_LIBRARY", REPO / "target" / "release" / "libmeshseq.so"))
os.environ["MESHSEQ_LIBRARY"] = str(LIBRARY)
CLI = Path(os.environ.get("MESHSEQ_CLI", REPO / "target" / "release" / "meshseq"))
DATA = Path(os.environ.get("MESHSEQ_DATA_DIR", REPO.parent / "shared" / "data"))


def _missing(what):
    if os.environ.get("CI") == "true":
        pytest.fail(f"CI=true but {what} is missing")
    pytest.skip(f"{what} is missing")


@pytest.fixture(scope="session")
def meshseq():
    if not LIBRARY.is_file():
        _missing(f"the library {LIBRARY} (cargo build --release -p meshseq-capi)")
    import meshseq as m

    m.load_library(LIBRARY)
    return m


@pytest.fixture(scope="session")
def cli():
    if not CLI.is_file():
        _missing(f"the CLI {CLI} (cargo build --release -p meshseq-cli)")

    def run(*args):
        out = subprocess.run([str(CLI), *map(str, args)], capture_output=True, text=True)
        assert out.returncode == 0, f"meshseq {args}: {out.stderr}"
        return out.stdout

    return run


@pytest.fixture(scope="session")
def cow_dir():
    d = DATA / "elastic-cow"
    if not d.is_dir():
        _missing(f"the shared data {d} (set MESHSEQ_DATA_DIR)")
    return d


@pytest.fixture(scope="session")
def cow(meshseq, cow_dir):
    return meshseq.read_obj_dir(cow_dir)


def octahedron(k=3):
    """A small closed mesh (V=6, F=8) over ``k`` frames, stretching in x."""
    import numpy as np

    v = np.array(
        [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64
    )
    f = np.array(
        [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]],
        dtype=np.uint32,
    )
    frames = np.stack([v * [1 + 0.1 * j, 1, 1] for j in range(k)])
    return f, frames


def sphere(subdivisions=2, k=4):
    """A closed genus-0 mesh: the octahedron subdivided ``subdivisions`` times
    onto the unit sphere (V = 4^s * 4 + 2; 66 for s = 2), over ``k`` frames
    stretching in x and moving in z. Returns ``(F x 3, K x V x 3)``."""
    import numpy as np

    f, x = octahedron(k=1)
    v = [tuple(p) for p in x[0]]
    tris = [tuple(t) for t in f.tolist()]
    for _ in range(subdivisions):
        mid = {}

        def midpoint(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                mid[key] = len(v)
                v.append(tuple((np.array(v[a]) + np.array(v[b])) / 2))
            return mid[key]

        new = []
        for a, b, c in tris:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            new += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
        tris = new
    p = np.array(v)
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    frames = np.stack([p * [1 + 0.1 * j, 1, 1] + [0, 0, 0.05 * j] for j in range(k)])
    return np.array(tris, dtype=np.uint32), frames


def grid(n=12, k=5):
    """An open flat mesh: ``n x n`` vertices on the unit square (z = 0), two
    triangles per cell, over ``k`` frames translating in x. Returns
    ``(F x 3, K x V x 3, boundary vertex indices)``."""
    import numpy as np

    u, v = (a.ravel() for a in np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n),
                                           indexing="ij"))
    p = np.stack([u, v, np.zeros(n * n)], axis=1)
    idx = np.arange(n * n).reshape(n, n)
    a, b, c, d = (idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(),
                  idx[:-1, 1:].ravel())
    f = np.concatenate([np.stack([a, b, c], axis=1), np.stack([a, c, d], axis=1)])
    frames = np.stack([p + [0.05 * j, 0, 0] for j in range(k)])
    boundary = np.flatnonzero((u == 0) | (u == 1) | (v == 0) | (v == 1))
    return f.astype(np.uint32), frames, boundary
