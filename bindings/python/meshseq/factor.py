"""Sparse Cholesky factorisation of ``A = alpha M - W + diag(d)``."""

import ctypes

import numpy as np

from . import _library as L
from ._handle import Handle, out_handle

_ORDERING = {"metis": 0, "metis-frame-graph": 1, "amd": 2}


def _void(a):
    return a.ctypes.data_as(ctypes.c_void_p)


class Factor(Handle):
    """The Cholesky factor of ``A = alpha M - W + diag(d)`` of a
    :class:`meshseq.Laplacian` (``n_total = V*K`` unknowns, index ``k*V + i``),
    optionally restricted to the unknowns ``free``.

    ``Factor(laplacian, alpha=0.0, diagonal=None, free=None,
    ordering="metis", supernodal=True, parallel=False)``:

    * ``alpha``: weight of the mass, finite and >= 0;
    * ``diagonal``: ``d``, ``n_total`` finite values >= 0, or None;
    * ``free``: strictly increasing global indices of the unknowns solved
      for, or None for all. A singular or indefinite ``A`` raises
      :class:`meshseq.NotPositiveDefiniteError` naming the unknown.
    """

    def __init__(self, laplacian, alpha=0.0, diagonal=None, free=None, ordering="metis",
                 supernodal=True, parallel=False):
        lib = L.lib()
        system = L.defaults(L.System, lib.meshseq_system_default)
        system.alpha = float(alpha)
        keep = []
        if diagonal is not None:
            d = np.ascontiguousarray(diagonal, dtype=np.float64).reshape(-1)
            if d.shape[0] != laplacian.n:
                raise ValueError(f"diagonal: {d.shape[0]} values for n = {laplacian.n} unknowns")
            keep.append(d)
            system.diagonal = d.ctypes.data_as(ctypes.POINTER(ctypes.c_double))
        if free is not None:
            f = np.asarray(free)
            if f.dtype.kind not in "iu":
                raise TypeError(f"free must be integer indices, got dtype {f.dtype}")
            if f.size and (f.min() < 0 or f.max() > np.iinfo(np.uint32).max):
                raise ValueError("free: indices must be in 0..2^32-1")
            f = np.ascontiguousarray(f, dtype=np.uint32).reshape(-1)
            keep.append(f)
            system.free = f.ctypes.data_as(ctypes.POINTER(ctypes.c_uint32))
            system.n_free = f.shape[0]
        opts = L.defaults(L.FactorOptions, lib.meshseq_factor_options_default)
        try:
            opts.ordering = _ORDERING[ordering]
        except KeyError:
            raise ValueError(f"ordering must be one of {', '.join(_ORDERING)}, got {ordering!r}") from None
        opts.supernodal = 1 if supernodal else 0
        opts.parallel = 1 if parallel else 0
        out = out_handle()
        L.check(lib.meshseq_factor_new(laplacian._handle(), ctypes.byref(system), ctypes.byref(opts),
                                       ctypes.byref(out)))
        self._own(out, lib.meshseq_factor_free)

    def _dims(self):
        d = [ctypes.c_size_t() for _ in range(3)]
        L.check(L.lib().meshseq_factor_dims(self._handle(), *map(ctypes.byref, d)))
        return [x.value for x in d]

    @property
    def n_free(self):
        """n, the unknowns solved for (the length of a solve's columns)."""
        return self._dims()[0]

    @property
    def n_total(self):
        """V*K, all unknowns of the Laplacian."""
        return self._dims()[1]

    @property
    def fill(self):
        """Stored entries of the Cholesky factor (diagonal included)."""
        return self._dims()[2]

    def solve(self, b):
        """Solves ``A x = b``. ``b``: ``n`` or ``n x nrhs`` (free unknowns in
        increasing global order; any float dtype and layout); returns ``x`` of
        the same shape, float64."""
        b = np.asarray(b)
        if b.dtype.kind not in "fiu":
            raise TypeError(f"b must be real numbers, got dtype {b.dtype}")
        n = self.n_free
        if b.ndim not in (1, 2) or b.shape[0] != n:
            raise ValueError(f"b must be n or n x nrhs with n = {n}, got shape {b.shape}")
        rhs = np.asfortranarray(b, dtype=np.float64)
        nrhs = 1 if b.ndim == 1 else b.shape[1]
        out = np.empty(rhs.shape, np.float64, order="F")
        if nrhs == 0:
            return out
        L.check(L.lib().meshseq_factor_solve_into(self._handle(), _void(rhs), _void(out), nrhs))
        return out

    def held_rhs(self, x_full, rhs):
        """``rhs + W[free, held] x_full[held]``: the right-hand side of a restricted
        solve with the held unknowns at ``x_full`` (``n_total`` or ``n_total x nrhs``);
        ``rhs``: ``n`` or ``n x nrhs``. Returns a new float64 array."""
        x = np.asfortranarray(x_full, dtype=np.float64)
        r = np.array(rhs, dtype=np.float64, order="F", copy=True)
        if x.shape[0] != self.n_total or r.shape[0] != self.n_free or x.shape[1:] != r.shape[1:]:
            raise ValueError(
                f"x_full must be {self.n_total} (x nrhs) and rhs {self.n_free} (x nrhs), "
                f"got {x.shape} and {r.shape}"
            )
        nrhs = 1 if r.ndim == 1 else r.shape[1]
        L.check(L.lib().meshseq_factor_held_rhs(self._handle(), _void(x), _void(r), nrhs))
        return r
