"""Space-time ARAP editing sessions."""

import ctypes
from dataclasses import dataclass

import numpy as np

from . import _library as L
from ._handle import Handle, out_handle
from ._progress import ProgressCallback

_TIME = {"free": 0, "fixed": 1}
_WEIGHTING = {"dec": 0, "uniform": 1, "uniform-gaussian-time": 2}
_METHOD = {"arap": 0, "sr-arap": 1}
_STOPPED_BY = {0: "iteration limit", 1: "coordinates", 2: "objective"}


def _void(a):
    return a.ctypes.data_as(ctypes.c_void_p)


def _options(settings):
    """The C options struct of the constructor's keyword settings."""
    opts = L.defaults(L.ArapOptions, L.lib().meshseq_arap_options_default)
    opts.beta = float(settings["beta"])
    opts.kappa = float(settings["kappa"])
    opts.tolerance = float(settings["tolerance"])
    opts.max_iterations = int(settings["max_iterations"])
    opts.anchor_roi_boundary = 1 if settings["anchor_roi_boundary"] else 0
    opts.anchor_window_ends = 1 if settings["anchor_window_ends"] else 0
    try:
        opts.time_mode = _TIME[settings["time"]]
        opts.weighting = _WEIGHTING[settings["weighting"]]
    except KeyError as e:
        raise ValueError(f"time must be free/fixed and weighting dec/uniform/"
                         f"uniform-gaussian-time, got {e.args[0]!r}") from None
    opts.gaussian_sigma = float(settings["gaussian_sigma"])
    opts.gaussian_radius = int(settings["gaussian_radius"])
    opts.objective_tolerance = float(settings["objective_tolerance"])
    opts.warm_start = 1 if settings["warm_start"] else 0
    opts.beta_relative = float(settings["beta_relative"])
    anderson = int(settings["anderson"])
    if anderson < 0:
        raise ValueError(f"anderson must be >= 0, got {anderson}")
    opts.anderson_history = anderson
    return opts


_SETUP_STAGES = ("measures", "matrices", "analysis", "numeric")
_NO_KEY_FRAME = 2 ** (8 * ctypes.sizeof(ctypes.c_size_t)) - 1


@dataclass(frozen=True)
class SetupProgress:
    """Passed to a set-up callable (see :meth:`ArapSession.deform`):
    ``stage`` is ``"measures"`` (per frame interval of the window's operator),
    ``"matrices"``, ``"analysis"`` or ``"numeric"`` (of a factorisation);
    ``key_frame`` the handle key frame whose static system is factorised, or
    None for the window's operator and the space-time system."""

    stage: str
    key_frame: object
    done: int
    total: int


@dataclass(frozen=True)
class Progress:
    """Passed to a progress callable after the initial guess (``iteration`` 0)
    and after every iteration, of each stage (see :meth:`ArapSession.deform`)."""

    iteration: int
    energy: float
    objective: float
    max_change: float


@dataclass(frozen=True)
class ArapStats:
    """What :meth:`ArapSession.deform` did (times in seconds, lengths in the
    positions' unit, time drift in frame-time units)."""

    iterations: int
    converged: bool
    energy: float
    objective: float
    constraint_residual: float
    max_time_drift: float
    kappa: float
    factor_seconds: float
    local_seconds: float
    global_seconds: float
    key_frame_seconds: float
    #: Which rule ended the space-time iteration: ``"coordinates"``,
    #: ``"objective"`` or ``"iteration limit"``.
    stopped_by: str
    key_frame_iterations: int
    #: The beta used (the resolved value when ``beta_relative`` was given).
    beta: float
    #: Accelerated steps kept and refused (both 0 for the plain iteration).
    anderson_accepted: int
    anderson_rejected: int


class ArapSession(Handle):
    """A space-time ARAP editing session on a :class:`meshseq.Sequence`.

    ``ArapSession(sequence, beta=1.0, kappa=0.0, tolerance=0.0,
    max_iterations=50, anchor_roi_boundary=True, anchor_window_ends=True,
    time="free", weighting="dec", gaussian_sigma=1.0, gaussian_radius=2,
    objective_tolerance=0.0, warm_start=True, beta_relative=0.0, anderson=5)``
    (``kappa`` 0: automatic; ``tolerance`` 0: 1e-3 of the bounding-box
    diagonal, a bound on the last step, not on the distance from the
    converged solution, which can be tens of tolerances;
    ``objective_tolerance`` 0: the library's default 1e-5, negative: that
    rule off; ``beta_relative`` r > 0: beta = r (mean edge / mean frame
    interval)^2; ``anderson``: history of the Anderson acceleration, 0 off).
    Region of interest: all vertices; window: all frames; no key frames. The
    operator is assembled by the first :meth:`deform`, for the frames the
    window touches only (``k0-1 .. k1+1``). One thread at a time.
    """

    def __init__(self, sequence, beta=1.0, kappa=0.0, tolerance=0.0, max_iterations=50,
                 anchor_roi_boundary=True, anchor_window_ends=True, time="free",
                 weighting="dec", gaussian_sigma=1.0, gaussian_radius=2,
                 objective_tolerance=0.0, warm_start=True, beta_relative=0.0, anderson=5):
        settings = dict(beta=beta, kappa=kappa, tolerance=tolerance,
                        max_iterations=max_iterations, anchor_roi_boundary=anchor_roi_boundary,
                        anchor_window_ends=anchor_window_ends, time=time, weighting=weighting,
                        gaussian_sigma=gaussian_sigma, gaussian_radius=gaussian_radius,
                        objective_tolerance=objective_tolerance, warm_start=warm_start,
                        beta_relative=beta_relative, anderson=anderson)
        lib = L.lib()
        opts = _options(settings)
        out = out_handle()
        L.check(lib.meshseq_arap_new(sequence._handle(), ctypes.byref(opts), ctypes.byref(out)))
        self._own(out, lib.meshseq_arap_free)
        self._shape = (sequence.n_frames, sequence.n_vertices, 3)
        self._settings = settings

    @property
    def options(self):
        """The session's settings, as the constructor's keywords (a copy)."""
        return dict(self._settings)

    def set_options(self, **changes):
        """Changes some of the constructor's settings (the others stay), for
        the next :meth:`deform`; the factorisations and the warm start are
        kept when the changed settings do not enter them (``tolerance``,
        ``max_iterations``, ``objective_tolerance``, ``anderson``,
        ``warm_start``). ``beta``, ``beta_relative`` and ``weighting`` fix
        the operator and cannot change (ValueError naming them, nothing
        changed). The drag recipe: ``set_options(anderson=0)`` while the
        handles move, ``set_options(anderson=5)`` and one more deform on
        release."""
        unknown = sorted(set(changes) - set(self._settings))
        if unknown:
            raise TypeError(f"set_options: unknown setting(s) {', '.join(unknown)}")
        settings = {**self._settings, **changes}
        opts = _options(settings)
        L.check(L.lib().meshseq_arap_set_options(self._handle(), ctypes.byref(opts)))
        self._settings = settings

    def set_key_frame_targets(self, frame, targets):
        """Moves the targets of key frame ``frame``'s handles (``H x 3``, in the
        order of the vertices given to :meth:`add_key_frame_handles`) without
        rebuilding its static system: the next :meth:`deform` reuses its
        factorisation and starts from the previous result (the fast path of
        an interactive drag). ``frame`` must have a handle key frame with
        ``H`` handles."""
        t = np.ascontiguousarray(targets, dtype=np.float64)
        if t.ndim != 2 or t.shape[1] != 3:
            raise ValueError(f"targets must be H x 3 (one row per handle), got {t.shape}")
        if frame < 0:
            raise ValueError(f"frame must be >= 0, got {frame}")
        L.check(L.lib().meshseq_arap_set_key_frame_targets(
            self._handle(), int(frame), _void(t), t.shape[0]))

    def set_region_of_interest(self, vertices=None):
        """The vertices that may move (distinct indices < V, any order), or None for all."""
        if vertices is None:
            L.check(L.lib().meshseq_arap_set_region_of_interest(self._handle(), None, 0))
            return
        v = _indices(vertices, "vertices")
        L.check(L.lib().meshseq_arap_set_region_of_interest(self._handle(), _void(v), v.shape[0]))

    def set_window(self, k0, k1):
        """Solve frames ``k0..=k1`` only (the others keep their rest positions)."""
        if k0 < 0 or k1 < 0:
            raise ValueError(f"window {k0}:{k1}: frames must be >= 0")
        L.check(L.lib().meshseq_arap_set_window(self._handle(), int(k0), int(k1)))

    def add_key_frame_handles(self, frame, vertices, targets, method="arap", sr_alpha=0.02):
        """Adds (or replaces) key frame ``frame``: a static ARAP (``method``
        ``"arap"`` or ``"sr-arap"`` with ``sr_alpha``) moves each of
        ``vertices`` (``H`` indices) to its row of ``targets`` (``H x 3``)."""
        lib = L.lib()
        v = _indices(vertices, "vertices")
        t = np.ascontiguousarray(targets, dtype=np.float64)
        if t.shape != (v.shape[0], 3):
            raise ValueError(f"targets must be {v.shape[0]} x 3 (one per handle), got {t.shape}")
        opts = L.defaults(L.KeyFrameOptions, lib.meshseq_key_frame_options_default)
        try:
            opts.method = _METHOD[method]
        except KeyError:
            raise ValueError(f"method must be 'arap' or 'sr-arap', got {method!r}") from None
        opts.sr_alpha = float(sr_alpha)
        L.check(lib.meshseq_arap_add_key_frame_handles_ex(
            self._handle(), int(frame), _void(v), _void(t), v.shape[0], ctypes.byref(opts)))

    def add_key_frame_positions(self, frame, positions):
        """Adds (or replaces) key frame ``frame`` as a whole edited frame (``V x 3``)."""
        p = np.ascontiguousarray(positions, dtype=np.float64)
        if p.shape != self._shape[1:]:
            raise ValueError(f"positions must be {self._shape[1]} x 3, got {p.shape}")
        L.check(L.lib().meshseq_arap_add_key_frame_positions_f64(self._handle(), int(frame), _void(p)))

    def clear_key_frames(self):
        """Removes every key frame."""
        L.check(L.lib().meshseq_arap_clear_key_frames(self._handle()))

    def reset(self):
        """Restores the result to the rest sequence (ROI, window, key frames stay)."""
        L.check(L.lib().meshseq_arap_reset(self._handle()))

    def deform(self, progress=None, setup_progress=None):
        """Runs the edit and returns :class:`ArapStats`.

        ``progress``: a callable taking a :class:`Progress`, called after the
        initial guess and after every iteration of every stage (from a library
        thread): the static edits of handle key frames first, in frame order,
        each counting from 0, then the space-time iteration;
        returning a true value cancels (:class:`meshseq.CancelledError`), and an
        exception it raises cancels the run and is re-raised here. On any
        failure the session keeps its previous result.

        ``setup_progress``: a callable taking a :class:`SetupProgress`, called
        as the set-up this deform does advances (the window's operator, then
        each factorisation; nothing when everything is reused), with the same
        rules for cancelling.
        """
        lib = L.lib()
        stats = L.ArapStats()
        stats.struct_size = ctypes.sizeof(L.ArapStats)
        callback = ProgressCallback(
            L.PROGRESS_FN, progress,
            lambda q: Progress(q.iteration, q.energy, q.objective, q.max_change))
        if setup_progress is None:
            status = lib.meshseq_arap_deform(self._handle(), callback.c_callback, None,
                                             ctypes.byref(stats))
        else:
            setup = ProgressCallback(
                L.SETUP_PROGRESS_FN, setup_progress,
                lambda q: SetupProgress(
                    _SETUP_STAGES[q.stage],
                    None if q.key_frame == _NO_KEY_FRAME else q.key_frame,
                    q.done, q.total))
            status = lib.meshseq_arap_deform_with_setup(
                self._handle(), callback.c_callback, setup.c_callback, None,
                ctypes.byref(stats))
            if setup.raised:
                setup.check(status)
        callback.check(status)
        return ArapStats(
            iterations=stats.iterations,
            converged=bool(stats.converged),
            energy=stats.energy,
            objective=stats.objective,
            constraint_residual=stats.constraint_residual,
            max_time_drift=stats.max_time_drift,
            kappa=stats.kappa,
            factor_seconds=stats.factor_seconds,
            local_seconds=stats.local_seconds,
            global_seconds=stats.global_seconds,
            key_frame_seconds=stats.key_frame_seconds,
            stopped_by=_STOPPED_BY.get(stats.stopped_by, "iteration limit"),
            key_frame_iterations=stats.key_frame_iterations,
            beta=stats.beta,
            anderson_accepted=stats.anderson_accepted,
            anderson_rejected=stats.anderson_rejected,
        )

    @property
    def positions(self):
        """The current result, ``K x V x 3`` float64 (a copy; the rest sequence
        before the first deformation and outside ROI x window)."""
        out = np.empty(self._shape, np.float64)
        L.check(L.lib().meshseq_arap_positions_f64(self._handle(), _void(out), out.size))
        return out

    def history(self):
        """``(energy, objective)`` after each global step of the last deformation
        (``iterations + 1`` values each, the initial guess first)."""
        lib = L.lib()
        count = ctypes.c_size_t()
        L.check(lib.meshseq_arap_history(self._handle(), None, None, 0, ctypes.byref(count)))
        e = np.empty(count.value)
        o = np.empty(count.value)
        if count.value:
            L.check(lib.meshseq_arap_history(self._handle(), _void(e), _void(o), count.value, None))
        return e, o


def _indices(values, name):
    a = np.asarray(values)
    if a.dtype.kind not in "iu":
        raise TypeError(f"{name} must be integer vertex indices, got dtype {a.dtype}")
    a = a.reshape(-1)
    if a.size and (a.min() < 0 or a.max() > np.iinfo(np.uint32).max):
        raise ValueError(f"{name}: indices must be in 0..2^32-1")
    return np.ascontiguousarray(a, dtype=np.uint32)
