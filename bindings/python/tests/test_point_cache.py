"""Point caches in Python: bit-exact round trips, the same sequence as the
OBJ frames (to float32), the Rust tool reads what Python writes, and
malformed files are refused by name."""

import numpy as np
import pytest

from conftest import octahedron


def _rest_obj(path, triangles, frame):
    lines = [f"v {p[0]!r} {p[1]!r} {p[2]!r}" for p in frame.tolist()]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in triangles.tolist()]
    path.write_text("\n".join(lines) + "\n")


def test_round_trips_and_read_cache(meshseq, cli, cow, tmp_path):
    from meshseq import point_cache as pc

    x = cow.positions
    times = np.arange(24, dtype=np.float32) / 24
    meshseq.write_mdd(tmp_path / "cow.mdd", x, times)
    meshseq.write_pc2(tmp_path / "cow.pc2", x, start=1.0, rate=1.0)
    _rest_obj(tmp_path / "rest.obj", cow.triangles, x[0])
    x32 = x.astype(np.float32)
    for name in ("cow.mdd", "cow.pc2"):
        data = (tmp_path / name).read_bytes()
        c = meshseq.read_point_cache(tmp_path / name)
        np.testing.assert_array_equal(c.points.view(np.uint32), x32.view(np.uint32))
        again = pc.mdd_bytes(c.points, c.times) if c.times is not None else pc.pc2_bytes(
            c.points, c.start, c.rate)
        assert again == data
        seq = meshseq.read_cache(tmp_path / "rest.obj", tmp_path / name)
        np.testing.assert_array_equal(seq.positions, x32.astype(np.float64))
        np.testing.assert_array_equal(seq.triangles, cow.triangles)
        # The Rust tool reads the Python-written file as the same sequence.
        info = cli("info", "--rest", tmp_path / "rest.obj", "--cache", tmp_path / name)
        assert "V = 2904" in info and "K = 24" in info
    np.testing.assert_array_equal(
        meshseq.read_cache(tmp_path / "rest.obj", tmp_path / "cow.mdd").times,
        times.astype(np.float64))
    np.testing.assert_array_equal(
        meshseq.read_cache(tmp_path / "rest.obj", tmp_path / "cow.pc2").times, np.arange(1.0, 25.0))


def test_malformed_caches_are_refused_by_name(meshseq, tmp_path):
    f, x = octahedron(k=3)
    _rest_obj(tmp_path / "rest.obj", f, x[0])
    meshseq.write_pc2(tmp_path / "ok.pc2", x)
    good = (tmp_path / "ok.pc2").read_bytes()
    cases = {
        "short.pc2": (good[:-5], "truncated"),
        "long.pc2": (good + b"\0" * 12, "bytes after the data"),
        "magic.pc2": (b"X" + good[1:], "POINTCACHE2"),
        "nan.pc2": (good[:32 + 16] + np.float32(np.nan).tobytes() + good[32 + 20:],
                    "frame 0, point 1"),
    }
    for name, (data, needle) in cases.items():
        (tmp_path / name).write_bytes(data)
        with pytest.raises(ValueError, match=needle) as info:
            meshseq.read_cache(tmp_path / "rest.obj", tmp_path / name)
        assert name in str(info.value)
    meshseq.write_mdd(tmp_path / "seven.mdd", np.zeros((2, 7, 3)), [0, 1])
    with pytest.raises(meshseq.DimensionMismatchError, match="7 points per frame"):
        meshseq.read_cache(tmp_path / "rest.obj", tmp_path / "seven.mdd")
    with pytest.raises(ValueError, match="not finite"):
        meshseq.write_pc2(tmp_path / "bad.pc2", np.full((2, 6, 3), np.inf))
    assert not (tmp_path / "bad.pc2").exists()
