"""The spectrum from Python: eigenpairs of -W phi = lambda M phi that are
sorted, M-orthonormal, have small residuals against the binding's own W and
mass, and agree with a dense solver; projections, filters and the heat-kernel
signature consistent with the eigenvectors; cancellation and bad options."""

import numpy as np
import pytest
import scipy.linalg

from conftest import sphere

K_PAIRS = 8


@pytest.fixture(scope="module")
def operator(meshseq):
    f, x = sphere(subdivisions=2, k=4)
    seq = meshseq.Sequence(f, x)
    lap = meshseq.Laplacian(seq, beta=1.0)
    return seq, lap


@pytest.fixture(scope="module")
def spectrum(meshseq, operator):
    _, lap = operator
    return meshseq.Spectrum(lap, K_PAIRS)


def test_eigenpairs_are_sorted_orthonormal_and_solve_the_problem(meshseq, operator):
    seq, lap = operator
    W, m = lap.W, lap.mass
    seen = []
    with meshseq.Spectrum(lap, K_PAIRS, progress=seen.append) as s:
        # The factorisation reports first, then every block step.
        stages = [p.stage for p in seen]
        n_factor = stages.index("iteration")
        assert set(stages[:n_factor]) == {"analysis", "numeric"}
        assert set(stages[n_factor:]) == {"iteration"}
        assert len(seen) - n_factor == s.stats.steps
        assert (s.n, s.k) == (lap.n, K_PAIRS) == (66 * 4, K_PAIRS)
        lam, phi = s.eigenvalues, s.eigenvectors
        st = s.stats
        assert lam.shape == (K_PAIRS,) and phi.shape == (lap.n, K_PAIRS)
        assert np.all(np.diff(lam) >= 0), lam
        # One connected component: one zero eigenvalue, its vector constant.
        assert st.kernel_dimension == 1
        assert abs(lam[0]) <= 1e-12 * st.lambda_bound, lam
        assert lam[1] > 1e-6 * st.lambda_bound, lam
        np.testing.assert_allclose(np.abs(phi[:, 0]), 1 / np.sqrt(m.sum()), rtol=1e-9)
        # M-orthonormal columns.
        gram = phi.T @ (m[:, None] * phi)
        np.testing.assert_allclose(gram, np.eye(K_PAIRS), rtol=0, atol=1e-10)
        # Residuals ||(-W - lambda M) phi||_{M^-1}, relative to lambda_bound.
        r = -(W @ phi) - lam * (m[:, None] * phi)
        rel = np.sqrt((r ** 2 / m[:, None]).sum(axis=0)) / st.lambda_bound
        assert rel.max() < 1e-9, rel
        assert st.max_residual < 1e-9 and st.orthonormality_error < 1e-10
        assert st.sigma < 0 and st.steps >= 1 and st.solves >= 1
        # The same eigenvalues as a dense generalised symmetric solver.
        dense = scipy.linalg.eigh(-W.toarray(), np.diag(m), eigvals_only=True)
        np.testing.assert_allclose(lam[1:], dense[1:K_PAIRS], rtol=1e-8)
        # One column at a time, and from the end.
        for i in (0, 3, K_PAIRS - 1):
            np.testing.assert_array_equal(s.eigenvector(i), phi[:, i])
        np.testing.assert_array_equal(s.eigenvector(-1), phi[:, -1])
    assert seen and all(p.wanted == K_PAIRS for p in seen)
    assert [p.steps for p in seen] == sorted(p.steps for p in seen)
    assert seen[-1].converged == K_PAIRS


def test_coefficients_reconstruct_and_filter(meshseq, operator, spectrum):
    seq, lap = operator
    s, m = spectrum, lap.mass
    phi = s.eigenvectors
    x = seq.positions.reshape(-1, 3)  # row k*V + i
    c = s.coefficients(x)
    assert c.shape == (K_PAIRS, 3)
    np.testing.assert_allclose(c, phi.T @ (m[:, None] * x), rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(s.coefficients(x[:, 2]), c[:, 2], rtol=1e-14, atol=1e-14)
    y = s.filter(x, np.ones(K_PAIRS))
    assert y.shape == x.shape
    # The unit gain is the M-orthogonal projection: reconstruct(coefficients)
    # and idempotent.
    np.testing.assert_allclose(s.reconstruct(c), y, rtol=0, atol=1e-12)
    np.testing.assert_allclose(s.filter(y, np.ones(K_PAIRS)), y, rtol=0, atol=1e-12)
    assert np.linalg.norm(y - x) > 1e-3 * np.linalg.norm(x)  # 8 pairs do not span the sphere
    # A gain on the first pair only keeps the mass-weighted mean.
    mean = (m[:, None] * x).sum(axis=0) / m.sum()
    e0 = np.zeros(K_PAIRS)
    e0[0] = 1.0
    np.testing.assert_allclose(s.filter(x, e0), np.broadcast_to(mean, x.shape), atol=1e-12)
    # A heat-diffusion gain equals the explicit sum.
    gain = np.exp(-0.3 * s.eigenvalues)
    np.testing.assert_allclose(s.filter(x[:, 0], gain), phi @ (gain * c[:, 0]), atol=1e-12)
    # Bad shapes before the library; a non-finite gain from it, named.
    with pytest.raises(ValueError, match="x must be"):
        s.coefficients(x[:-1])
    with pytest.raises(ValueError, match="coefficients must be"):
        s.reconstruct(np.ones((K_PAIRS + 1, 3)))
    with pytest.raises(ValueError, match="gain"):
        s.filter(x, np.ones(K_PAIRS - 1))
    bad = np.ones(K_PAIRS)
    bad[2] = np.nan
    with pytest.raises(meshseq.InvalidArgumentError, match=r"gain\[2\]"):
        s.filter(x, bad)
    with pytest.raises(TypeError):
        s.coefficients(np.zeros(lap.n, dtype=complex))


def test_heat_kernel_signature(meshseq, operator, spectrum):
    seq, _ = operator
    s = spectrum
    times = [0.0, 0.1, 1.0]
    h = s.heat_kernel_signature(times)
    assert h.shape == (s.n, len(times))
    phi, lam = s.eigenvectors, s.eigenvalues
    expected = (phi ** 2) @ np.exp(-np.outer(lam, times))
    np.testing.assert_allclose(h, expected, rtol=1e-12, atol=0)
    np.testing.assert_array_equal(s.heat_kernel_signature(0.1), h[:, 1])
    # Decreasing in t at every vertex-frame.
    assert np.all(np.diff(h, axis=1) <= 0)
    assert h.reshape(seq.n_frames, seq.n_vertices, len(times)).shape == (4, 66, 3)
    with pytest.raises(meshseq.InvalidArgumentError, match=r"times\[1\]"):
        s.heat_kernel_signature([0.5, -1.0])


def test_a_progress_exception_cancels_and_is_reraised(meshseq, operator):
    _, lap = operator

    class Stop(Exception):
        pass

    calls = []

    def boom(p):
        calls.append(p)
        raise Stop("enough")

    with pytest.raises(Stop) as info:
        meshseq.Spectrum(lap, K_PAIRS, progress=boom)
    assert isinstance(info.value.__cause__, meshseq.CancelledError)
    assert len(calls) == 1  # the first report (of the factorisation) cancelled it
    assert calls[0].stage == "analysis" and calls[0].steps == 0
    with pytest.raises(meshseq.CancelledError) as info:
        meshseq.Spectrum(lap, K_PAIRS, progress=lambda p: p.steps >= 1)
    assert info.value.status_name == "MESHSEQ_ERR_CANCELLED"
    with pytest.raises(TypeError, match="callable"):
        meshseq.Spectrum(lap, K_PAIRS, progress=3)


def test_bad_options_raise_with_a_message(meshseq, operator, spectrum):
    _, lap = operator
    with pytest.raises(meshseq.InvalidArgumentError) as info:
        meshseq.Spectrum(lap, 0)
    assert "k must be >= 1" in info.value.message
    with pytest.raises(meshseq.InvalidArgumentError, match=r"k \+ 3 \* block_size") as info:
        meshseq.Spectrum(lap, lap.n - 12)  # k + 3 * block_size must stay below n
    assert info.value.status_name == "MESHSEQ_ERR_INVALID_ARGUMENT"
    with pytest.raises(meshseq.InvalidArgumentError, match="sigma must be"):
        meshseq.Spectrum(lap, 4, sigma=1.0)
    with pytest.raises(meshseq.InvalidArgumentError, match="tolerance must be"):
        meshseq.Spectrum(lap, 4, tolerance=2.0)
    with pytest.raises(meshseq.InvalidArgumentError, match="block_size must be >= 1"):
        meshseq.Spectrum(lap, 4, block_size=0)
    with pytest.raises(ValueError, match="k must be >= 0"):
        meshseq.Spectrum(lap, -1)
    with pytest.raises(TypeError, match="k must be an integer"):
        meshseq.Spectrum(lap, 2.5)
    with pytest.raises(meshseq.InvalidArgumentError, match="index 8 is out of range"):
        spectrum.eigenvector(K_PAIRS)


def test_the_spectrum_outlives_its_laplacian_and_closes(meshseq):
    f, x = sphere(subdivisions=1, k=3)
    with meshseq.Sequence(f, x) as seq, meshseq.Laplacian(seq) as lap:
        expected_n = lap.n
        s = meshseq.Spectrum(lap, 3, block_size=2)
    assert lap.closed and s.n == expected_n == 18 * 3
    assert s.eigenvalues.shape == (3,)
    assert repr(s) == f"<meshseq.Spectrum n={expected_n} k=3>"
    with s:
        pass
    assert s.closed and repr(s) == "<meshseq.Spectrum (closed)>"
    with pytest.raises(ValueError, match="closed"):
        s.eigenvalues
    s.close()  # idempotent
