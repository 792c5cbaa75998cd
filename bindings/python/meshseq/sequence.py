"""Mesh sequences: ``V`` vertices, ``F`` triangles, ``K >= 2`` frames."""

import ctypes
import os

import numpy as np

from . import _library as L
from . import point_cache
from ._handle import Handle, out_handle

_DEGENERATE = {"fail": 0, "skip": 1}


def _sequence_options(degenerate):
    lib = L.lib()
    opts = L.defaults(L.SequenceOptions, lib.meshseq_sequence_options_default)
    try:
        opts.degenerate_policy = _DEGENERATE[degenerate]
    except KeyError:
        raise ValueError(f"degenerate must be 'fail' or 'skip', got {degenerate!r}") from None
    return opts


def _times_array(times, n_frames):
    if times is None:
        return None
    t = np.ascontiguousarray(times, dtype=np.float64).reshape(-1)
    if n_frames is not None and t.shape[0] != n_frames:
        raise ValueError(f"times: {t.shape[0]} values for K = {n_frames} frames")
    return t


def _ptr(a):
    return None if a is None else a.ctypes.data_as(ctypes.c_void_p)


class Sequence(Handle):
    """A validated, immutable mesh sequence.

    ``Sequence(triangles, positions, times=None, degenerate="fail")``:

    * ``triangles``: ``F x 3`` integer vertex indices (0-based, < V);
    * ``positions``: ``K x V x 3`` float32 or float64, frame-major (any
      memory layout; it is copied);
    * ``times``: ``K`` strictly increasing finite frame times, or None for
      ``0, 1, ..., K-1``;
    * ``degenerate``: ``"fail"`` (zero-area or collapsing triangles are an
      error) or ``"skip"`` (they get zero weight).

    Invalid input raises the :class:`meshseq.MeshseqError` subclass naming
    the culprit (e.g. :class:`meshseq.NonManifoldEdgeError`); an array of
    the wrong type or shape raises ``TypeError`` / ``ValueError``.
    """

    def __init__(self, triangles, positions, times=None, degenerate="fail"):
        lib = L.lib()
        tri = np.asarray(triangles)
        if tri.dtype.kind not in "iu":
            raise TypeError(f"triangles must be integers, got dtype {tri.dtype}")
        if tri.ndim != 2 or tri.shape[1] != 3:
            raise ValueError(f"triangles must be F x 3, got shape {tri.shape}")
        if tri.size and (tri.min() < 0 or tri.max() > np.iinfo(np.uint32).max):
            raise ValueError("triangles: vertex indices must be in 0..2^32-1")
        tri = np.ascontiguousarray(tri, dtype=np.uint32)
        pos = np.asarray(positions)
        if pos.dtype == np.float32:
            new = lib.meshseq_sequence_new_f32
        elif pos.dtype == np.float64:
            new = lib.meshseq_sequence_new_f64
        else:
            raise TypeError(f"positions must be float32 or float64, got dtype {pos.dtype}")
        if pos.ndim != 3 or pos.shape[2] != 3:
            raise ValueError(f"positions must be K x V x 3, got shape {pos.shape}")
        pos = np.ascontiguousarray(pos)
        k, v = pos.shape[0], pos.shape[1]
        t = _times_array(times, k)
        opts = _sequence_options(degenerate)
        out = out_handle()
        L.check(new(v, tri.shape[0], k, _ptr(tri), _ptr(pos), _ptr(t), ctypes.byref(opts),
                    ctypes.byref(out)))
        self._own(out, lib.meshseq_sequence_free)

    @classmethod
    def _adopt(cls, ptr):
        self = cls.__new__(cls)
        self._own(ptr, L.lib().meshseq_sequence_free)
        return self

    def _counts(self):
        c = [ctypes.c_size_t() for _ in range(4)]
        L.check(L.lib().meshseq_sequence_counts(self._handle(), *map(ctypes.byref, c)))
        return [x.value for x in c]

    @property
    def n_vertices(self):
        """V, vertices per frame."""
        return self._counts()[0]

    @property
    def n_triangles(self):
        """F, triangles."""
        return self._counts()[1]

    @property
    def n_frames(self):
        """K, frames."""
        return self._counts()[2]

    @property
    def n_edges(self):
        """E, unique edges."""
        return self._counts()[3]

    @property
    def triangles(self):
        """``F x 3`` uint32 vertex indices, as given."""
        f = self.n_triangles
        out = np.empty((f, 3), np.uint32)
        L.check(L.lib().meshseq_sequence_triangles(self._handle(), _ptr(out), out.size))
        return out

    @property
    def edges(self):
        """``E x 2`` uint32 ``(i, j)`` with ``i < j``, sorted (the order of per-edge arrays)."""
        out = np.empty((self.n_edges, 2), np.uint32)
        L.check(L.lib().meshseq_sequence_edges(self._handle(), _ptr(out), out.size))
        return out

    @property
    def positions(self):
        """``K x V x 3`` float64 positions (a copy)."""
        v, _, k, _ = self._counts()
        out = np.empty((k, v, 3), np.float64)
        for f in range(k):
            L.check(
                L.lib().meshseq_sequence_frame_positions_f64(
                    self._handle(), f, out[f].ctypes.data_as(ctypes.c_void_p), 3 * v
                )
            )
        return out

    @property
    def times(self):
        """``K`` float64 frame times, increasing."""
        out = np.empty(self.n_frames, np.float64)
        L.check(L.lib().meshseq_sequence_times(self._handle(), _ptr(out), out.size))
        return out

    @property
    def bounding_box(self):
        """``(min, max)``, two length-3 float64 arrays over all frames."""
        lo, hi = np.empty(3), np.empty(3)
        L.check(L.lib().meshseq_sequence_bounding_box(self._handle(), _ptr(lo), _ptr(hi)))
        return lo, hi

    def smoothed(self, strength=1.0, beta=1.0, iterations=1, reassemble=True,
                 spatial_dual="cotangent", degenerate="fail", restore_volume=False,
                 held_vertices=(), held_frames=(), progress=None):
        """The space-time smoothed copy of this sequence, a new :class:`Sequence`
        (same triangles and times): :func:`meshseq.smooth` of ``self``, whose
        documentation gives the arguments."""
        from .smoothing import smooth

        return smooth(self, strength=strength, beta=beta, iterations=iterations,
                      reassemble=reassemble, spatial_dual=spatial_dual, degenerate=degenerate,
                      restore_volume=restore_volume, held_vertices=held_vertices,
                      held_frames=held_frames, progress=progress)

    def __repr__(self):
        if self.closed:
            return "<meshseq.Sequence (closed)>"
        v, f, k, _ = self._counts()
        return f"<meshseq.Sequence V={v} F={f} K={k}>"


def read_obj_dir(path, times=None, degenerate="fail"):
    """Loads a folder of per-frame OBJ files (sorted by name, same faces) as a
    :class:`Sequence`; ``times``: ``K`` values or None for ``0..K-1``.
    Raises :class:`meshseq.IoError`, :class:`meshseq.ParseError` (file and
    line named), :class:`meshseq.FrameMismatchError`, ..."""
    lib = L.lib()
    opts = _sequence_options(degenerate)
    t = _times_array(times, None)
    out = out_handle()
    L.check(
        lib.meshseq_sequence_read_obj_dir(
            os.fsencode(path), _ptr(t), ctypes.byref(opts), ctypes.byref(out)
        )
    )
    return Sequence._adopt(out)


def read_cache(rest_obj, cache_path, degenerate="fail"):
    """A :class:`Sequence` from a rest mesh (an OBJ of triangles: its faces
    are used) and a point cache of its vertices (``.mdd`` or ``.pc2``), with
    the cache's frame times (MDD's times; PC2's ``start + k * rate``).

    Malformed caches raise ``ValueError`` naming the file and the problem
    (truncated, wrong counts, NaN); a cache whose point count is not the rest
    mesh's vertex count raises :class:`meshseq.DimensionMismatchError`."""
    n_vertices, triangles = point_cache.read_obj_triangles(rest_obj)
    cache = point_cache.read_point_cache(cache_path)
    if cache.points.shape[1] != n_vertices:
        from .errors import BY_STATUS

        raise BY_STATUS[8](
            8,
            "dimension mismatch",
            f"{cache_path}: {cache.points.shape[1]} points per frame, but the rest mesh "
            f"{rest_obj} has {n_vertices} vertices",
        )
    return Sequence(triangles, cache.points, cache.frame_times, degenerate)
