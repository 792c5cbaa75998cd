"""The space-time (3D+t) Laplace operator of a sequence."""

import ctypes

import numpy as np
import scipy.sparse

from . import _library as L
from ._handle import Handle, out_handle

_SPATIAL_DUAL = {"cotangent": 0, "barycentric": 1}
_QUADRATURE = {"adaptive": 0, "fixed": 1}
_WEIGHTING = {"dec": 0, "uniform": 1, "uniform-gaussian-time": 2}
_DEGENERATE = {"fail": 0, "skip": 1}
_MATRIX = {"W": 0, "L": 1, "Delta_u": 2}


def _choice(table, value, name):
    try:
        return table[value]
    except KeyError:
        raise ValueError(
            f"{name} must be one of {', '.join(map(repr, table))}, got {value!r}"
        ) from None


class Laplacian(Handle):
    """The operator of a :class:`meshseq.Sequence`: stiffness ``W``, mass ``M``,
    ``L = M^-1/2 W M^-1/2`` and ``Delta_u = M^-1 W``, all ``n x n`` with
    ``n = V*K`` and the global index ``k*V + i`` of vertex ``i`` at frame ``k``.

    ``Laplacian(sequence, beta=1.0, spatial_dual="cotangent",
    quadrature="adaptive", quadrature_tolerance=1e-10, quadrature_nodes=4,
    degenerate="fail", weighting="dec", gaussian_sigma=1.0,
    gaussian_radius=2)``: ``beta`` (> 0) is the time scale of the metric
    ``diag(beta, 1, 1, 1)``; ``weighting`` is ``"dec"`` (the paper's dual
    cells), ``"uniform"`` or ``"uniform-gaussian-time"`` (with
    ``gaussian_sigma`` and ``gaussian_radius`` in frames).

    The matrices are copied out of the library on first access and cached.
    """

    def __init__(
        self,
        sequence,
        beta=1.0,
        spatial_dual="cotangent",
        quadrature="adaptive",
        quadrature_tolerance=1e-10,
        quadrature_nodes=4,
        degenerate="fail",
        weighting="dec",
        gaussian_sigma=1.0,
        gaussian_radius=2,
    ):
        lib = L.lib()
        opts = L.defaults(L.LaplacianOptions, lib.meshseq_laplacian_options_default)
        opts.beta = float(beta)
        opts.spatial_dual = _choice(_SPATIAL_DUAL, spatial_dual, "spatial_dual")
        opts.quadrature = _choice(_QUADRATURE, quadrature, "quadrature")
        opts.quadrature_tolerance = float(quadrature_tolerance)
        opts.quadrature_nodes = int(quadrature_nodes)
        opts.degenerate_policy = _choice(_DEGENERATE, degenerate, "degenerate")
        opts.weighting = _choice(_WEIGHTING, weighting, "weighting")
        opts.gaussian_sigma = float(gaussian_sigma)
        opts.gaussian_radius = int(gaussian_radius)
        out = out_handle()
        L.check(lib.meshseq_laplacian_new(sequence._handle(), ctypes.byref(opts), ctypes.byref(out)))
        self._own(out, lib.meshseq_laplacian_free)
        self.beta = opts.beta
        self._cache = {}

    def _dims(self):
        d = [ctypes.c_size_t() for _ in range(5)]
        L.check(L.lib().meshseq_laplacian_dims(self._handle(), *map(ctypes.byref, d)))
        return [x.value for x in d]

    @property
    def n_vertices(self):
        """V."""
        return self._dims()[0]

    @property
    def n_frames(self):
        """K."""
        return self._dims()[1]

    @property
    def n(self):
        """``n = V*K``, rows (= columns) of the matrices."""
        return self._dims()[2]

    def matrix(self, which="W"):
        """``"W"``, ``"L"`` or ``"Delta_u"`` as an ``n x n`` ``scipy.sparse.csr_matrix``
        (float64, sorted indices, explicit zeros kept; a copy owned by Python)."""
        code = _choice(_MATRIX, which, "matrix")
        if which not in self._cache:
            _, _, n, nnz, _ = self._dims()
            indptr = np.empty(n + 1, np.uintp)
            indices = np.empty(nnz, np.uint32)
            values = np.empty(nnz, np.float64)
            L.check(
                L.lib().meshseq_laplacian_export(
                    self._handle(), code, 0,
                    indptr.ctypes.data_as(ctypes.c_void_p), indptr.size,
                    indices.ctypes.data_as(ctypes.c_void_p), indices.size,
                    values.ctypes.data_as(ctypes.c_void_p), values.size,
                )
            )
            index_type = np.int32 if max(n, nnz) < 2**31 else np.int64
            m = scipy.sparse.csr_matrix(
                (values, indices.astype(index_type), indptr.astype(index_type)), shape=(n, n)
            )
            m.has_sorted_indices = True
            self._cache[which] = m
        return self._cache[which]

    @property
    def W(self):
        """The stiffness ``W`` (symmetric, negative semi-definite), ``n x n`` csr_matrix."""
        return self.matrix("W")

    @property
    def L(self):
        """The symmetric Laplacian ``M^-1/2 W M^-1/2``, ``n x n`` csr_matrix."""
        return self.matrix("L")

    @property
    def Delta_u(self):
        """The unsymmetrised Laplacian ``M^-1 W``, ``n x n`` csr_matrix."""
        return self.matrix("Delta_u")

    @property
    def mass(self):
        """The mass (diagonal of ``M``, the dual cell measures), ``n`` float64, entry ``k*V + i``."""
        if "mass" not in self._cache:
            out = np.empty(self.n, np.float64)
            L.check(
                L.lib().meshseq_laplacian_mass(
                    self._handle(), out.ctypes.data_as(ctypes.c_void_p), out.size
                )
            )
            self._cache["mass"] = out
        return self._cache["mass"]

    def __repr__(self):
        if self.closed:
            return "<meshseq.Laplacian (closed)>"
        v, k, n, nnz, _ = self._dims()
        return f"<meshseq.Laplacian V={v} K={k} n={n} nnz={nnz} beta={self.beta}>"
