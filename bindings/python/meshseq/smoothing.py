"""Space-time smoothing of a sequence's positions: ``(M - t W) X' = M X`` per
coordinate, returned as a new :class:`meshseq.Sequence`."""

import ctypes
from dataclasses import dataclass

import numpy as np

from . import _library as L
from ._handle import out_handle
from ._progress import ProgressCallback
from .arap import _indices
from .laplacian import _DEGENERATE, _SPATIAL_DUAL, _choice


_SMOOTHING_STAGES = ("steps", "measures", "matrices", "analysis", "numeric")


@dataclass(frozen=True)
class SmoothingProgress:
    """Passed to a progress callable before the first implicit step
    (``steps_done`` 0) and after each one (``stage`` ``"steps"``;
    ``steps_total`` is ``iterations``, 0 when ``strength`` is 0 and nothing is
    done), and inside each step that assembles and factorises: ``stage``
    ``"measures"`` and ``"matrices"`` (the operator on the current result),
    then ``"analysis"`` and ``"numeric"`` (the factorisation), ``done`` of
    ``total`` units of the stage."""

    steps_done: int
    steps_total: int
    stage: str = "steps"
    done: int = 0
    total: int = 0


def smooth(sequence, strength=1.0, beta=1.0, iterations=1, reassemble=True,
           spatial_dual="cotangent", degenerate="fail", restore_volume=False,
           held_vertices=(), held_frames=(), progress=None):
    """The smoothed copy of ``sequence`` (same triangles and times), a new
    :class:`meshseq.Sequence`; ``sequence`` is not changed.

    * ``strength``: finite and >= 0, dimensionless: each step solves
      ``(M - t W) X' = M X`` with ``t = strength * l^2``, ``l`` the input's
      mean edge length; 0 returns a copy;
    * ``beta``: the operator's time scale, finite and > 0;
    * ``iterations``: implicit steps, >= 1;
    * ``reassemble``: re-assemble the operator on the current result before
      each step after the first (False: reuse the first factorisation);
    * ``spatial_dual``: ``"cotangent"`` or ``"barycentric"``;
    * ``degenerate``: ``"fail"`` or ``"skip"`` (degenerate triangles in the
      operator and in the validation of the result);
    * ``restore_volume``: rescale each frame's free vertices about their
      centroid to the input frame's enclosed volume (closed meshes) or surface
      area (open meshes);
    * ``held_vertices``: vertex indices ``< V`` kept in every frame;
      ``held_frames``: frame indices ``< K`` kept entirely (bit for bit);
    * ``progress``: a callable taking a :class:`SmoothingProgress` (from a
      library thread); a true return value cancels
      (:class:`meshseq.CancelledError`), and an exception it raises cancels
      the smoothing and is re-raised here.

    Bad options raise :class:`meshseq.InvalidArgumentError` naming them, a held
    index out of range :class:`meshseq.IndexOutOfRangeError`.
    """
    lib = L.lib()
    opts = L.defaults(L.SmoothingOptions, lib.meshseq_smoothing_options_default)
    opts.strength = float(strength)
    opts.beta = float(beta)
    if isinstance(iterations, bool) or not isinstance(iterations, int):
        try:
            iterations = int(iterations.__index__())
        except AttributeError:
            raise TypeError(
                f"iterations must be an integer, got {type(iterations).__name__}") from None
    if not 0 <= iterations <= 0xFFFFFFFF:  # 0 is the library's to refuse
        raise ValueError(f"iterations must be in 1..2^32-1, got {iterations}")
    opts.iterations = iterations
    opts.reassemble = 1 if reassemble else 0
    opts.spatial_dual = _choice(_SPATIAL_DUAL, spatial_dual, "spatial_dual")
    opts.degenerate_policy = _choice(_DEGENERATE, degenerate, "degenerate")
    opts.restore_volume = 1 if restore_volume else 0
    hv = _held(held_vertices, "held_vertices")
    hf = _held(held_frames, "held_frames")
    callback = ProgressCallback(L.SMOOTHING_PROGRESS_FN, progress,
                                lambda p: SmoothingProgress(p.steps_done, p.steps_total,
                                                            _SMOOTHING_STAGES[p.stage],
                                                            p.done, p.total))
    out = out_handle()
    status = lib.meshseq_smooth(
        sequence._handle(), ctypes.byref(opts),
        hv.ctypes.data_as(ctypes.c_void_p) if hv.size else None, hv.size,
        hf.ctypes.data_as(ctypes.c_void_p) if hf.size else None, hf.size,
        callback.c_callback, None, ctypes.byref(out))
    callback.check(status)
    # The result is of the input's class (no import of the sequence module,
    # whose `Sequence.smoothed` calls this function).
    return type(sequence)._adopt(out)


def _held(values, name):
    """Indices as uint32 (an empty sequence of any type is no index)."""
    if values is None or np.size(values) == 0:
        return np.empty(0, np.uint32)
    return _indices(values, name)
