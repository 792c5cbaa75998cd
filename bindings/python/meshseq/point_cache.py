"""Point caches in NumPy: MDD (big-endian) and PC2 (little-endian), the same
formats as the Rust library's ``meshseq::io`` (see its documentation).

* MDD: ``int32 K``, ``int32 V``, ``K float32`` frame times, ``K x V x 3 float32``.
* PC2: ``b"POINTCACHE2\\0"``, ``int32`` version 1, ``int32 V``, ``float32``
  start frame, ``float32`` sample rate, ``int32 K``, ``K x V x 3 float32``.
"""

import os
from dataclasses import dataclass

import numpy as np

PC2_MAGIC = b"POINTCACHE2\0"
_PC2_HEADER = 32


@dataclass
class PointCache:
    """``points``: ``K x V x 3`` float32; ``times``: ``K`` float32 (MDD) or
    None; ``start``, ``rate``: the PC2 sample timing (frames) or None."""

    points: np.ndarray
    times: np.ndarray = None
    start: float = None
    rate: float = None

    @property
    def frame_times(self):
        """``K`` float64 frame times: MDD's times or PC2's ``start + k * rate``."""
        if self.times is not None:
            return self.times.astype(np.float64)
        k = np.arange(self.points.shape[0], dtype=np.float64)
        return np.float64(np.float32(self.start)) + k * np.float64(np.float32(self.rate))


def _error(name, message):
    return ValueError(f"{name}: {message}")


def _check_length(data, expected, what, name):
    if len(data) < expected:
        raise _error(name, f"truncated: {what} need {expected} bytes, the file has {len(data)}")
    if len(data) > expected:
        raise _error(
            name,
            f"{len(data) - expected} bytes after the data ({what} need {expected} bytes): "
            "wrong counts in the header?",
        )


def _check_finite(points, name):
    bad = ~np.isfinite(points).all(axis=2)
    if bad.any():
        k, i = np.argwhere(bad)[0]
        raise _error(name, f"frame {k}, point {i}: {points[k, i].tolist()} is not finite")


def parse_mdd(data, name="<mdd>"):
    """Parses MDD bytes into a :class:`PointCache`; ``ValueError`` naming the problem."""
    if len(data) < 8:
        raise _error(name, f"truncated: the MDD header needs 8 bytes, the file has {len(data)}")
    k, v = (int(x) for x in np.frombuffer(data, ">i4", 2))
    if k < 0:
        raise _error(name, f"the frame count is {k}, must be >= 0")
    if v <= 0:
        raise _error(name, f"the point count is {v}, must be > 0")
    _check_length(data, 8 + 4 * k + 12 * k * v, f"K={k} frames of V={v} points", name)
    times = np.frombuffer(data, ">f4", k, 8).astype(np.float32)
    if not np.isfinite(times).all():
        j = int(np.argmin(np.isfinite(times)))
        raise _error(name, f"frame {j}: time {times[j]} is not finite")
    points = np.frombuffer(data, ">f4", 3 * k * v, 8 + 4 * k).astype(np.float32).reshape(k, v, 3)
    _check_finite(points, name)
    return PointCache(points=points, times=times)


def parse_pc2(data, name="<pc2>"):
    """Parses PC2 bytes into a :class:`PointCache`; ``ValueError`` naming the problem."""
    if len(data) < _PC2_HEADER:
        raise _error(
            name, f"truncated: the PC2 header needs {_PC2_HEADER} bytes, the file has {len(data)}"
        )
    if bytes(data[:12]) != PC2_MAGIC:
        raise _error(name, 'not a PC2 file (it does not start with "POINTCACHE2\\0")')
    version, v = (int(x) for x in np.frombuffer(data, "<i4", 2, 12))
    start, rate = (float(x) for x in np.frombuffer(data, "<f4", 2, 20))
    k = int(np.frombuffer(data, "<i4", 1, 28)[0])
    if version != 1:
        raise _error(name, f"PC2 version {version}; only version 1 is known")
    if v <= 0:
        raise _error(name, f"the point count is {v}, must be > 0")
    if k < 0:
        raise _error(name, f"the sample count is {k}, must be >= 0")
    _check_length(data, _PC2_HEADER + 12 * k * v, f"K={k} samples of V={v} points", name)
    if not np.isfinite(start):
        raise _error(name, f"start frame {start} is not finite")
    if not (np.isfinite(rate) and rate > 0):
        raise _error(name, f"sample rate {rate} is not finite and > 0")
    points = np.frombuffer(data, "<f4", 3 * k * v, _PC2_HEADER).astype(np.float32).reshape(k, v, 3)
    _check_finite(points, name)
    return PointCache(points=points, start=start, rate=rate)


def read_point_cache(path):
    """Reads ``path`` (``.mdd`` or ``.pc2``, by extension) into a :class:`PointCache`."""
    ext = os.path.splitext(os.fspath(path))[1].lower()
    with open(path, "rb") as f:
        data = f.read()
    if ext == ".mdd":
        return parse_mdd(data, os.fspath(path))
    if ext == ".pc2":
        return parse_pc2(data, os.fspath(path))
    raise ValueError(f"{path}: not a point cache (the extension must be .mdd or .pc2)")


def _points_f32(points):
    p = np.asarray(points)
    if p.ndim != 3 or p.shape[2] != 3:
        raise ValueError(f"points must be K x V x 3, got shape {p.shape}")
    p = p.astype(np.float32)
    _check_finite(p, "points")
    return p


def mdd_bytes(points, times):
    """MDD bytes of ``points`` (``K x V x 3``, rounded to float32) and ``times`` (``K``)."""
    p = _points_f32(points)
    t = np.asarray(times, dtype=np.float32).reshape(-1)
    if t.shape[0] != p.shape[0]:
        raise ValueError(f"{t.shape[0]} frame times for {p.shape[0]} frames")
    header = np.array([p.shape[0], p.shape[1]], ">i4").tobytes()
    return header + t.astype(">f4").tobytes() + p.astype(">f4").tobytes()


def pc2_bytes(points, start=0.0, rate=1.0):
    """PC2 bytes of ``points`` (``K x V x 3``, rounded to float32), first sample at
    frame ``start``, ``rate`` frames between samples (> 0)."""
    p = _points_f32(points)
    if not (np.isfinite(rate) and rate > 0):
        raise ValueError(f"sample rate {rate} is not finite and > 0")
    header = (
        PC2_MAGIC
        + np.array([1, p.shape[1]], "<i4").tobytes()
        + np.array([start, rate], "<f4").tobytes()
        + np.array([p.shape[0]], "<i4").tobytes()
    )
    return header + p.astype("<f4").tobytes()


def write_mdd(path, points, times):
    """Writes :func:`mdd_bytes` to ``path`` (complete or not at all: via a temporary file)."""
    _write_atomic(path, mdd_bytes(points, times))


def write_pc2(path, points, start=0.0, rate=1.0):
    """Writes :func:`pc2_bytes` to ``path`` (complete or not at all: via a temporary file)."""
    _write_atomic(path, pc2_bytes(points, start, rate))


def _write_atomic(path, data):
    path = os.fspath(path)
    tmp = f"{path}.tmp-{os.getpid()}"
    try:
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def read_obj_triangles(path):
    """Vertex count and ``F x 3`` uint32 triangles of an OBJ file (``v`` and
    ``f`` lines; ``f`` corners may be ``i``, ``i/t``, ``i//n``, ``i/t/n``, negative
    indices count from the end). Polygons with more than three corners are
    refused (triangulate them first)."""
    n_vertices = 0
    triangles = []
    with open(path, encoding="utf-8") as f:
        for line_no, line in enumerate(f, 1):
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                n_vertices += 1
            elif parts[0] == "f":
                corners = []
                for c in parts[1:]:
                    try:
                        i = int(c.split("/")[0])
                    except ValueError:
                        raise ValueError(f"{path}:{line_no}: bad face corner {c!r}") from None
                    corners.append(i - 1 if i > 0 else n_vertices + i)
                if len(corners) != 3:
                    raise ValueError(
                        f"{path}:{line_no}: a face with {len(corners)} corners; "
                        "only triangles are read here (triangulate the rest mesh)"
                    )
                triangles.append(corners)
    if n_vertices == 0:
        raise ValueError(f"{path}: no vertices")
    return n_vertices, np.array(triangles, dtype=np.uint32).reshape(-1, 3)
