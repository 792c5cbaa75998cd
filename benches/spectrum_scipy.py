#!/usr/bin/env python3
"""SciPy baseline for `meshseq spectrum`: eigsh(-W, k, M, sigma) (ARPACK,
shift-invert with SuperLU) on the matrices `meshseq laplacian` wrote, timed
end to end (the factorisation included), with the true residuals measured
the way meshseq measures its own:

    ||(-W - lambda M) phi||_{M^-1} / lambda_bound,  phi^T M phi = 1,
    lambda_bound = max_u sum_v |W_uv| / m_u.

Usage: spectrum_scipy.py W.mtx W.mass.mtx K SIGMA [REPEATS [TOL]]
TOL is eigsh's relative accuracy of the Ritz values (default 0: machine
precision). Prints one JSON object.
"""
import json
import sys
import time

import numpy as np
import scipy
import scipy.io
import scipy.sparse as sp
from scipy.sparse.linalg import eigsh


def main():
    w_path, m_path, k, sigma = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
    repeats = int(sys.argv[5]) if len(sys.argv) > 5 else 1
    tol = float(sys.argv[6]) if len(sys.argv) > 6 else 0.0
    w = sp.csc_matrix(scipy.io.mmread(w_path))
    m = np.asarray(scipy.io.mmread(m_path)).ravel()
    a = (-w).tocsc()
    mass = sp.diags(m).tocsc()
    bound = float(np.max(np.asarray(abs(w).sum(axis=1)).ravel() / m))
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        values, vectors = eigsh(a, k=k, M=mass, sigma=sigma, which="LM", tol=tol)
        times.append(time.perf_counter() - t0)
    order = np.argsort(values)
    values, vectors = values[order], vectors[:, order]
    # M-normalise (ARPACK returns M-orthonormal vectors already; this is a no-op check).
    norms = np.sqrt(np.einsum("ij,i,ij->j", vectors, m, vectors))
    vectors = vectors / norms
    r = a @ vectors - (m[:, None] * vectors) * values[None, :]
    residuals = np.sqrt(np.einsum("ij,i->j", r * r, 1.0 / m)) / bound
    gram = vectors.T @ (m[:, None] * vectors)
    print(json.dumps({
        "scipy": scipy.__version__,
        "n": int(a.shape[0]),
        "k": k,
        "sigma": sigma,
        "tol": tol,
        "seconds": sorted(times),
        "median_seconds": float(np.median(times)),
        "eigenvalues": values.tolist(),
        "max_residual": float(residuals.max()),
        "orthonormality_error": float(np.abs(gram - np.eye(k)).max()),
    }))


if __name__ == "__main__":
    main()
