"""The operator from Python: bit for bit the CLI's Matrix Market export,
and a factor solve with a small residual."""

import numpy as np
import scipy.io
import scipy.sparse


def _same_bits(a, b):
    """Same pattern (explicit zeros dropped) and bitwise equal values."""
    a, b = a.tocsr(copy=True), b.tocsr(copy=True)
    for m in (a, b):
        m.sum_duplicates()
        m.eliminate_zeros()
        m.sort_indices()
    assert a.shape == b.shape
    np.testing.assert_array_equal(a.indptr, b.indptr)
    np.testing.assert_array_equal(a.indices, b.indices)
    np.testing.assert_array_equal(a.data.view(np.uint64), b.data.view(np.uint64))


def test_W_and_mass_equal_the_cli_export_bit_for_bit(meshseq, cli, cow_dir, cow, tmp_path):
    beta = 0.5
    out = tmp_path / "W.mtx"
    cli("laplacian", cow_dir, "--beta", beta, "--out", out)
    lap = meshseq.Laplacian(cow, beta=beta)
    W = lap.W
    assert isinstance(W, scipy.sparse.csr_matrix)
    assert W.shape == (2904 * 24, 2904 * 24)
    assert W.has_sorted_indices
    _same_bits(W, scipy.io.mmread(str(out)))
    mass = scipy.io.mmread(str(tmp_path / "W.mass.mtx")).reshape(-1)
    assert lap.mass.shape == (lap.n,)
    np.testing.assert_array_equal(lap.mass.view(np.uint64), mass.view(np.uint64))
    # The other two matrices are consistent with W and M.
    m = lap.mass
    Lu = lap.Delta_u
    np.testing.assert_allclose((scipy.sparse.diags(m) @ Lu - W).data, 0, atol=1e-9 * abs(W.data).max())
    Ls = lap.L
    s = 1 / np.sqrt(m)
    np.testing.assert_allclose((Ls - scipy.sparse.diags(s) @ W @ scipy.sparse.diags(s)).data, 0,
                               atol=1e-9 * abs(Ls.data).max())
    lap.close()
    assert lap.closed


def test_factor_solve_residual(meshseq, cow):
    # The first four frames of the cow.
    seq = meshseq.Sequence(cow.triangles, cow.positions[:4], cow.times[:4])
    with meshseq.Laplacian(seq, beta=1.0) as lap:
        W, m = lap.W, lap.mass
        alpha = 50.0
        A = alpha * scipy.sparse.diags(m) - W
        rng = np.random.default_rng(7)
        b = rng.standard_normal((lap.n, 3))
        with meshseq.Factor(lap, alpha=alpha) as f:
            assert (f.n_free, f.n_total) == (lap.n, lap.n)
            x = f.solve(b)
            assert x.shape == b.shape
            r = np.linalg.norm(A @ x - b) / np.linalg.norm(b)
            assert r < 1e-12, r
            # A single column and a float32, C-ordered right-hand side agree.
            np.testing.assert_allclose(f.solve(b[:, 1].astype(np.float32)),
                                       f.solve(b[:, 1].astype(np.float32).astype(np.float64)))

        # Restricted to the odd unknowns with a diagonal d; held unknowns at x_full.
        free = np.arange(1, lap.n, 2)
        d = rng.uniform(0, 1, lap.n)
        with meshseq.Factor(lap, alpha=0.0, diagonal=d, free=free) as f:
            assert f.n_free == free.size
            A = (-W + scipy.sparse.diags(d)).tocsr()
            Aff = A[free][:, free]
            bf = rng.standard_normal(free.size)
            xf = f.solve(bf)
            r = np.linalg.norm(Aff @ xf - bf) / np.linalg.norm(bf)
            assert r < 1e-10, r
            # held_rhs adds the coupling W[free, held] x_held.
            x_full = rng.standard_normal(lap.n)
            held = np.setdiff1d(np.arange(lap.n), free)
            expected = bf + (W[free][:, held] @ x_full[held])
            np.testing.assert_allclose(f.held_rhs(x_full, bf), expected, rtol=1e-12, atol=1e-12)
