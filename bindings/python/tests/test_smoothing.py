"""Smoothing from Python: held frames and vertices kept bit for bit, noise
reduced, progress before the first step and after each, cancellation, and
bad options as exceptions."""

import numpy as np
import pytest

from conftest import grid, sphere


def _rms(a, b):
    return float(np.sqrt(((a - b) ** 2).sum(axis=-1).mean()))


@pytest.fixture(scope="module")
def noisy(meshseq):
    f, clean = sphere(subdivisions=2, k=5)
    rng = np.random.default_rng(17)
    x = clean + rng.normal(scale=0.02, size=clean.shape)
    return clean, meshseq.Sequence(f, x)


def test_held_frames_and_vertices_are_kept_bit_for_bit(meshseq, noisy):
    _, seq = noisy
    x = seq.positions
    held_v = [0, 5, 40]
    with seq.smoothed(strength=1.0, held_frames=[0, 3], held_vertices=held_v) as out:
        assert isinstance(out, meshseq.Sequence) and out is not seq
        y = out.positions
        np.testing.assert_array_equal(out.triangles, seq.triangles)
        np.testing.assert_array_equal(out.times, seq.times)
    assert y.shape == x.shape
    for k in (0, 3):
        np.testing.assert_array_equal(y[k].view(np.uint64), x[k].view(np.uint64))
    np.testing.assert_array_equal(y[:, held_v].view(np.uint64), x[:, held_v].view(np.uint64))
    free = np.setdiff1d(np.arange(seq.n_vertices), held_v)
    for k in (1, 2, 4):
        assert np.abs(y[k, free] - x[k, free]).min() > 0, k
    # The input is not changed, and the module function is the same computation.
    np.testing.assert_array_equal(seq.positions, x)
    again = meshseq.smooth(seq, strength=1.0, held_frames=(0, 3), held_vertices=np.array(held_v))
    np.testing.assert_array_equal(again.positions.view(np.uint64), y.view(np.uint64))
    # Strength 0 is a copy.
    np.testing.assert_array_equal(seq.smoothed(strength=0.0).positions, x)


def test_noise_is_reduced(meshseq):
    # A flat grid with normal noise inside and its clean boundary held.
    f, clean, boundary = grid(n=12, k=5)
    inner = np.setdiff1d(np.arange(clean.shape[1]), boundary)
    rng = np.random.default_rng(3)
    x = clean.copy()
    x[:, inner, 2] += rng.normal(scale=0.03, size=(clean.shape[0], inner.size))
    seq = meshseq.Sequence(f, x)
    before = _rms(x, clean)
    once = seq.smoothed(held_vertices=boundary).positions
    twice = seq.smoothed(iterations=2, held_vertices=boundary).positions
    assert _rms(once, clean) < 0.4 * before, (before, _rms(once, clean))
    assert _rms(twice, clean) < 0.8 * _rms(once, clean)
    for k in range(clean.shape[0]):  # every frame, not only on average
        assert _rms(once[k], clean[k]) < 0.5 * _rms(x[k], clean[k]), k


def _volumes(triangles, positions):
    a, b, c = (positions[:, triangles[:, j]] for j in range(3))
    return np.einsum("kfi,kfi->k", a, np.cross(b, c)) / 6


def test_restore_volume_keeps_each_frames_volume(meshseq, noisy):
    _, seq = noisy
    f, x = seq.triangles, seq.positions
    shrunk = seq.smoothed(strength=1.0).positions
    restored = seq.smoothed(strength=1.0, restore_volume=True).positions
    assert np.all(_volumes(f, shrunk) < 0.95 * _volumes(f, x))
    np.testing.assert_allclose(_volumes(f, restored), _volumes(f, x), rtol=1e-9)


def test_progress_sees_every_step(meshseq, noisy):
    _, seq = noisy
    for reassemble in (True, False):
        seen = []
        seq.smoothed(strength=0.5, iterations=3, reassemble=reassemble, progress=seen.append)
        between = [(p.steps_done, p.steps_total) for p in seen if p.stage == "steps"]
        assert between == [(j, 3) for j in range(4)]
        # Inside each step that assembles: the operator, then its factorisation.
        for step in range(3):
            stages = [p.stage for p in seen if p.steps_done == step and p.stage != "steps"]
            distinct = [s for i, s in enumerate(stages) if i == 0 or stages[i - 1] != s]
            expected = ["measures", "matrices", "analysis", "numeric"]
            assert distinct == (expected if reassemble or step == 0 else []), (step, distinct)
        assert all(0 <= p.done <= p.total for p in seen)
    seen = []
    seq.smoothed(strength=0.0, progress=seen.append)
    assert all(p.steps_total == 0 for p in seen)


def test_a_progress_exception_cancels_and_is_reraised(meshseq, noisy):
    _, seq = noisy

    class Stop(Exception):
        pass

    seen = []

    def boom(p):
        seen.append(p.steps_done)
        if p.steps_done == 1:
            raise Stop("enough")

    with pytest.raises(Stop) as info:
        seq.smoothed(iterations=3, progress=boom)
    assert isinstance(info.value.__cause__, meshseq.CancelledError)
    assert seen[-1] == 1 and set(seen[:-1]) == {0}
    with pytest.raises(meshseq.CancelledError):
        meshseq.smooth(seq, progress=lambda p: True)


def test_bad_options_raise(meshseq, noisy):
    _, seq = noisy
    with pytest.raises(meshseq.InvalidArgumentError, match="strength must be finite and >= 0") as info:
        seq.smoothed(strength=-1.0)
    assert info.value.status_name == "MESHSEQ_ERR_INVALID_ARGUMENT"
    with pytest.raises(meshseq.InvalidArgumentError, match="strength"):
        seq.smoothed(strength=float("nan"))
    with pytest.raises(meshseq.InvalidArgumentError, match="beta"):
        seq.smoothed(beta=0.0)
    with pytest.raises(meshseq.InvalidArgumentError, match="iterations"):
        seq.smoothed(iterations=0)
    with pytest.raises(ValueError, match="iterations"):
        seq.smoothed(iterations=-1)
    with pytest.raises(ValueError, match="spatial_dual"):
        seq.smoothed(spatial_dual="nope")
    with pytest.raises(ValueError, match="degenerate"):
        seq.smoothed(degenerate="ignore")
    with pytest.raises(meshseq.IndexOutOfRangeError, match="held vertex"):
        seq.smoothed(held_vertices=[seq.n_vertices])
    with pytest.raises(meshseq.IndexOutOfRangeError, match="held frame"):
        seq.smoothed(held_frames=[seq.n_frames])
    with pytest.raises(TypeError, match="held_frames"):
        seq.smoothed(held_frames=[0.5])
