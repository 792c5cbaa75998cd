"""The k smallest eigenpairs of a space-time Laplacian, and what they are used
for: projection coefficients, reconstruction, spectral filters and the
space-time heat-kernel signature."""

import ctypes
from dataclasses import dataclass

import numpy as np

from . import _library as L
from ._handle import Handle, out_handle
from ._progress import ProgressCallback


def _void(a):
    return a.ctypes.data_as(ctypes.c_void_p)


def _count(value, name, minimum=0):
    """``value`` as a Python int >= ``minimum`` (the library checks the rest)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__}")
    if value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {value}")
    return int(value)


def _real(a, name):
    a = np.asarray(a)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"{name} must be real numbers, got dtype {a.dtype}")
    return a


_SPECTRUM_STAGES = ("analysis", "numeric", "iteration")


@dataclass(frozen=True)
class SpectrumProgress:
    """Passed to a progress callable through the factorisation of
    ``-W - sigma M`` (``stage`` ``"analysis"`` then ``"numeric"``, ``done`` of
    ``total`` units; ``steps``, ``restarts`` and ``solves`` 0, ``converged``
    the kernel's exact pairs) and after every block Lanczos step
    (``stage`` ``"iteration"``, ``done`` and ``total`` 0)."""

    steps: int
    restarts: int
    solves: int
    converged: int
    wanted: int
    stage: str = "iteration"
    done: int = 0
    total: int = 0


@dataclass(frozen=True)
class SpectrumStats:
    """What the computation of a :class:`Spectrum` did: block steps, thick
    restarts, factor solves (columns), the kernel dimension (connected
    components), the shift ``sigma`` used, ``lambda_bound`` (>= the largest
    eigenvalue), the largest relative residual
    ``||(-W - lambda M) phi||_{M^-1} / lambda_bound``, ``max |Phi^T M Phi - I|``
    and wall-clock seconds."""

    steps: int
    restarts: int
    solves: int
    kernel_dimension: int
    sigma: float
    lambda_bound: float
    max_residual: float
    orthonormality_error: float
    factor_seconds: float
    solve_seconds: float
    basis_seconds: float
    total_seconds: float


class Spectrum(Handle):
    """The ``k`` smallest eigenpairs of ``-W phi = lambda M phi`` of a
    :class:`meshseq.Laplacian` (``lambda >= 0`` ascending, the ``phi``
    M-orthonormal: ``Phi^T diag(mass) Phi = I``), by shift-invert block Lanczos.
    Rows are the ``n = V*K`` unknowns, row ``k*V + i`` for vertex ``i`` at
    frame ``k``.

    ``Spectrum(laplacian, k, sigma=None, tolerance=None, block_size=None,
    max_restarts=None, progress=None)``; None takes the library's default:

    * ``k``: eigenpairs wanted, >= 1 with ``k + 3 * block_size < n``;
    * ``sigma``: the shift, finite and < 0 (``-W - sigma M`` is factorised);
      None (or 0) for ``-1e-6 * lambda_bound``;
    * ``tolerance``: relative residual, ``0 < tolerance < 1`` (default 1e-10);
    * ``block_size``: columns per block solve, >= 1 (default 4);
    * ``max_restarts``: thick restarts before :class:`meshseq.NotConvergedError`
      (default 200);
    * ``progress``: a callable taking a :class:`SpectrumProgress` after every
      block step (possibly from a library thread); a true return value cancels
      (:class:`meshseq.CancelledError`), and an exception it raises cancels the
      computation and is re-raised here.

    Bad options raise :class:`meshseq.InvalidArgumentError` naming them. The
    spectrum keeps what it needs: the Laplacian may be closed afterwards. Any
    number of threads may use one spectrum at once. :attr:`stats` tells what
    the computation did.
    """

    def __init__(self, laplacian, k, sigma=None, tolerance=None, block_size=None,
                 max_restarts=None, progress=None):
        lib = L.lib()
        opts = L.defaults(L.SpectrumOptions, lib.meshseq_spectrum_options_default)
        opts.k = _count(k, "k")
        if sigma is not None:
            opts.sigma = float(sigma)
        if tolerance is not None:
            opts.tolerance = float(tolerance)
        if block_size is not None:
            opts.block_size = _count(block_size, "block_size")
        if max_restarts is not None:
            opts.max_restarts = _count(max_restarts, "max_restarts")
        stats = L.SpectrumStats()
        stats.struct_size = ctypes.sizeof(L.SpectrumStats)
        callback = ProgressCallback(
            L.SPECTRUM_PROGRESS_FN, progress,
            lambda p: SpectrumProgress(p.steps, p.restarts, p.solves, p.converged, p.wanted,
                                       _SPECTRUM_STAGES[p.stage], p.done, p.total))
        out = out_handle()
        status = lib.meshseq_spectrum_new(laplacian._handle(), ctypes.byref(opts),
                                          callback.c_callback, None, ctypes.byref(stats),
                                          ctypes.byref(out))
        callback.check(status)
        self._own(out, lib.meshseq_spectrum_free)
        n, kk = ctypes.c_size_t(), ctypes.c_size_t()
        L.check(lib.meshseq_spectrum_dims(self._handle(), ctypes.byref(n), ctypes.byref(kk)))
        self._n, self._k = n.value, kk.value
        self._stats = SpectrumStats(**{name: getattr(stats, name)
                                       for name in SpectrumStats.__dataclass_fields__})

    @property
    def n(self):
        """``n = V*K``, rows of the eigenvectors."""
        self._handle()
        return self._n

    @property
    def k(self):
        """The number of eigenpairs."""
        self._handle()
        return self._k

    @property
    def stats(self):
        """:class:`SpectrumStats` of the computation."""
        return self._stats

    @property
    def eigenvalues(self):
        """The ``k`` eigenvalues, ascending, float64 (units 1 / length^2; a copy)."""
        out = np.empty(self._k, np.float64)
        L.check(L.lib().meshseq_spectrum_eigenvalues(self._handle(), _void(out), out.size))
        return out

    @property
    def eigenvectors(self):
        """``Phi``, ``n x k`` float64 (column ``i`` for eigenvalue ``i``,
        M-orthonormal columns; Fortran-ordered; a copy)."""
        out = np.empty((self._n, self._k), np.float64, order="F")
        L.check(L.lib().meshseq_spectrum_eigenvectors(self._handle(), _void(out), out.size))
        return out

    def eigenvector(self, i):
        """Eigenvector ``i`` (``0 <= i < k``), ``n`` float64; a negative ``i``
        counts from the end. Out of range: :class:`meshseq.InvalidArgumentError`."""
        i = _count(i, "i", minimum=-self._k)
        if i < 0:
            i += self._k
        out = np.empty(self._n, np.float64)
        L.check(L.lib().meshseq_spectrum_eigenvector(self._handle(), i, _void(out), out.size))
        return out

    def _signals(self, x, rows, name):
        """``x`` (``rows`` or ``rows x c``) as a Fortran float64 array and its column count."""
        x = _real(x, name)
        if x.ndim not in (1, 2) or x.shape[0] != rows:
            raise ValueError(f"{name} must be {rows} or {rows} x c, got shape {x.shape}")
        return np.asfortranarray(x, dtype=np.float64), 1 if x.ndim == 1 else x.shape[1]

    def coefficients(self, x):
        """``C = Phi^T M x`` of signals ``x``: ``n`` (one signal) or ``n x c``
        (e.g. positions ``K x V x 3`` reshaped to ``n x 3``); returns ``k`` or
        ``k x c`` float64."""
        xs, ncols = self._signals(x, self._n, "x")
        out = np.empty((self._k,) + xs.shape[1:], np.float64, order="F")
        if ncols:
            L.check(L.lib().meshseq_spectrum_coefficients(self._handle(), _void(xs), ncols,
                                                          _void(out)))
        return out

    def reconstruct(self, coefficients):
        """``x = Phi C`` from coefficients ``C`` (``k`` or ``k x c``); returns
        ``n`` or ``n x c`` float64."""
        cs, ncols = self._signals(coefficients, self._k, "coefficients")
        out = np.empty((self._n,) + cs.shape[1:], np.float64, order="F")
        if ncols:
            L.check(L.lib().meshseq_spectrum_reconstruct(self._handle(), _void(cs), ncols,
                                                         _void(out)))
        return out

    def filter(self, x, gain):
        """``sum_i gain[i] phi_i phi_i^T M x`` of signals ``x`` (``n`` or
        ``n x c``); ``gain``: ``k`` finite values, one per eigenvalue
        (ascending). All ones: the M-orthogonal projection onto the
        eigenvectors' span. Returns an array of ``x``'s shape, float64."""
        xs, ncols = self._signals(x, self._n, "x")
        g = np.ascontiguousarray(_real(gain, "gain"), dtype=np.float64)
        if g.shape != (self._k,):
            raise ValueError(f"gain must have k = {self._k} values, got shape {g.shape}")
        out = np.empty(xs.shape, np.float64, order="F")
        if ncols:
            L.check(L.lib().meshseq_spectrum_filter(self._handle(), _void(xs), ncols, _void(g),
                                                    _void(out)))
        return out

    def heat_kernel_signature(self, times):
        """``HKS(u, t) = sum_i exp(-lambda_i t) phi_i(u)^2`` of every
        vertex-frame ``u = k*V + i``: ``times`` a sequence of ``T`` finite
        values >= 0 (units length^2) gives ``n x T`` float64 (column ``j`` for
        ``times[j]``; ``.reshape(K, V, T)`` splits the frames); a scalar time
        gives ``n``. A negative or non-finite time raises
        :class:`meshseq.InvalidArgumentError`."""
        t = _real(times, "times")
        scalar = t.ndim == 0
        if t.ndim > 1:
            raise ValueError(f"times must be a scalar or one-dimensional, got shape {t.shape}")
        t = np.ascontiguousarray(t, dtype=np.float64).reshape(-1)
        out = np.empty((self._n, t.size), np.float64, order="F")
        if t.size:
            L.check(L.lib().meshseq_spectrum_heat_kernel_signature(self._handle(), _void(t),
                                                                   t.size, _void(out)))
        return out[:, 0] if scalar else out

    def __repr__(self):
        if self.closed:
            return "<meshseq.Spectrum (closed)>"
        return f"<meshseq.Spectrum n={self._n} k={self._k}>"
