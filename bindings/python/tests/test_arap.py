"""ARAP from Python: the same edit as the CLI (the Rust library), bit for bit."""

import json

import numpy as np
import pytest

KEY, WINDOW = 10, (8, 13)


def _cow_edit(cow):
    """Top 10% of frame KEY pushed sideways, bottom 15% held."""
    rest = cow.positions[KEY]
    y = rest[:, 1]
    lo, hi = cow.bounding_box
    shift = 0.05 * float(np.linalg.norm(hi - lo))
    top = np.flatnonzero(y > y.max() - 0.1 * (y.max() - y.min()))
    bottom = np.flatnonzero(y < y.min() + 0.15 * (y.max() - y.min()))
    return top, bottom, shift


def test_an_edit_equals_the_cli_edit(meshseq, cli, cow_dir, cow, tmp_path):
    top, bottom, shift = _cow_edit(cow)
    edit = {
        "beta": 1.0,
        "key_frames": [{
            "frame": KEY,
            "moves": [{"vertices": top.tolist(), "translate": [shift, 0.0, 0.0]}],
            "fixed": bottom.tolist(),
        }],
    }
    (tmp_path / "edit.json").write_text(json.dumps(edit))
    cli("edit", cow_dir, "--edit", tmp_path / "edit.json", "--out", tmp_path / "out",
        "--window", f"{WINDOW[0]}:{WINDOW[1]}")
    expected = meshseq.read_obj_dir(tmp_path / "out").positions

    rest = cow.positions[KEY]
    vertices = np.concatenate([top, bottom])
    targets = np.concatenate([rest[top] + [shift, 0, 0], rest[bottom]])
    order = np.argsort(vertices)  # the CLI passes handles by vertex index
    seen = []
    with meshseq.ArapSession(cow, beta=1.0) as session:
        session.set_window(*WINDOW)
        session.set_region_of_interest(None)
        session.add_key_frame_handles(KEY, vertices[order], targets[order])
        stats = session.deform(progress=seen.append)
        got = session.positions
        energy, objective = session.history()
    assert got.shape == (24, 2904, 3)
    np.testing.assert_array_equal(got.view(np.uint64), expected.view(np.uint64))
    assert stats.iterations >= 1
    # The static edit of the key frame is reported first (counting from 0),
    # then the space-time iteration: its initial guess and every iteration.
    iterations = [p.iteration for p in seen]
    n_space_time = stats.iterations + 1
    assert iterations[-n_space_time:] == list(range(n_space_time))
    key_stage = iterations[:-n_space_time]
    assert key_stage == list(range(len(key_stage)))
    assert energy.shape == (stats.iterations + 1,)
    assert np.all(np.diff(objective) <= 1e-12 * objective[:-1])
    # Outside the window nothing moved; inside, the top moved by about `shift`.
    np.testing.assert_array_equal(got[:WINDOW[0]], cow.positions[:WINDOW[0]])
    moved = np.linalg.norm(got[KEY, top] - rest[top], axis=1)
    assert abs(moved.mean() - shift) < 0.2 * shift, (moved.mean(), shift)


def test_progress_exceptions_cancel_and_are_reraised(meshseq, cow):
    top, bottom, shift = _cow_edit(cow)
    rest = cow.positions[KEY]
    with meshseq.ArapSession(cow, max_iterations=5) as session:
        session.set_window(*WINDOW)
        session.add_key_frame_handles(KEY, top, rest[top] + [shift, 0, 0])

        class Stop(Exception):
            pass

        def boom(p):
            if p.iteration == 1:
                raise Stop("enough")

        with pytest.raises(Stop) as info:
            session.deform(progress=boom)
        assert isinstance(info.value.__cause__, meshseq.CancelledError)
        # The session keeps its previous result (the rest sequence).
        np.testing.assert_array_equal(session.positions, cow.positions)

        with pytest.raises(meshseq.CancelledError) as info:
            session.deform(progress=lambda p: True)
        assert info.value.status_name == "MESHSEQ_ERR_CANCELLED"
        stats = session.deform()
        assert stats.iterations <= 5
        assert not np.array_equal(session.positions, cow.positions)


def test_setup_progress_reports_the_stages_and_cancels(meshseq, cow):
    top, bottom, shift = _cow_edit(cow)
    rest = cow.positions[KEY]
    with meshseq.ArapSession(cow, max_iterations=3) as session:
        session.set_window(*WINDOW)
        session.add_key_frame_handles(KEY, top, rest[top] + [shift, 0, 0])

        class Stop(Exception):
            pass

        before = []

        def boom(p):
            before.append(p)
            if p.stage == "numeric":
                raise Stop("enough")

        with pytest.raises(Stop) as info:
            session.deform(setup_progress=boom)
        assert isinstance(info.value.__cause__, meshseq.CancelledError)
        np.testing.assert_array_equal(session.positions, cow.positions)
        # The window's frames and one interval on each side, where they exist.
        first, last = max(WINDOW[0] - 1, 0), min(WINDOW[1] + 1, cow.n_frames - 1)
        assert before[0] == meshseq.SetupProgress("measures", None, 0, last - first)
        assert before[-1] == meshseq.SetupProgress("numeric", None, 0, before[-1].total)

        # The window's operator was kept: the next deform factorises only.
        seen = []
        session.deform(setup_progress=seen.append)
        stages = [(p.stage, p.key_frame) for p in seen]
        assert ("measures", None) not in stages, stages
        for stage in [("analysis", None), ("numeric", None), ("analysis", KEY), ("numeric", KEY)]:
            assert stage in stages, stages
        # Everything is reused by the next deform: nothing is reported.
        again = []
        session.deform(setup_progress=again.append)
        assert again == []


def test_anderson_option_converges_in_fewer_iterations(meshseq, cow):
    top, bottom, shift = _cow_edit(cow)
    rest = cow.positions[KEY]
    tight = dict(tolerance=1e-6, objective_tolerance=-1.0, max_iterations=2000)
    results = {}
    for anderson in (0, 5):
        with meshseq.ArapSession(cow, anderson=anderson, **tight) as session:
            session.set_window(*WINDOW)
            vertices = np.concatenate([top, bottom])
            targets = np.vstack([rest[top] + [shift, 0, 0], rest[bottom]])
            session.add_key_frame_handles(KEY, vertices, targets)
            stats = session.deform()
            assert stats.converged
            results[anderson] = (stats, session.positions)
    # Several times fewer iterations to the same coordinate tolerance (measured
    # on this edit: 65 against 679), and the same edit: the two stop at
    # different distances from the common fixed point (the plain iteration's
    # small steps stop it early), and their key-frame stages stop at
    # different points too, so the results agree to the tolerance's order,
    # not to rounding (measured: 8.6e-5 apart at a tolerance of 1e-7).
    (plain, x_plain), (fast, x_fast) = results[0], results[5]
    assert 4 * fast.iterations < plain.iterations, (fast.iterations, plain.iterations)
    lo, hi = cow.bounding_box
    assert np.abs(x_fast - x_plain).max() <= 1e-3 * float(np.linalg.norm(hi - lo))
    with pytest.raises(meshseq.InvalidArgumentError, match="anderson"):
        meshseq.ArapSession(cow, anderson=1000)
    with pytest.raises(ValueError, match="anderson"):
        meshseq.ArapSession(cow, anderson=-1)


def test_a_drag_moves_targets_without_refactorising(meshseq, cow):
    """The host's drag recipe: handles once, the plain iteration while the
    targets move, the default (accelerated) iteration on release."""
    top, bottom, shift = _cow_edit(cow)
    rest = cow.positions[KEY]
    vertices = np.concatenate([top, bottom])

    def targets(fraction):
        return np.concatenate([rest[top] + [fraction * shift, 0, 0], rest[bottom]])

    def drag(session, bad_calls):
        session.set_window(*WINDOW)
        session.add_key_frame_handles(KEY, vertices, targets(0.25))
        first = session.deform()
        assert first.factor_seconds > 0.0
        session.set_options(anderson=0)
        assert session.options["anderson"] == 0
        for fraction in (0.5, 0.75, 1.0):
            session.set_key_frame_targets(KEY, targets(fraction))
            step = session.deform()
            # Neither the window's operator nor the space-time system is rebuilt.
            assert step.factor_seconds == 0.0
            assert (step.anderson_accepted, step.anderson_rejected) == (0, 0)
            assert step.stopped_by in ("coordinates", "objective")
            assert step.beta == 1.0
            moved = session.positions[KEY][top] - rest[top]
            assert abs(float(np.median(moved[:, 0])) - fraction * shift) < 0.05 * shift
        bad_calls(session)
        session.set_options(anderson=5)
        release = session.deform()
        assert release.factor_seconds == 0.0
        assert release.anderson_accepted > 0
        assert release.key_frame_iterations >= 1
        assert np.abs(session.positions[KEY][top] - targets(1.0)[: len(top)]).max() < 1e-2 * shift
        return session.positions

    def rejected(session):
        """Bad calls, each named, none changing the session."""
        with pytest.raises(ValueError, match="beta"):
            session.set_options(beta=2.0)
        assert session.options["beta"] == 1.0
        with pytest.raises(TypeError, match="betta"):
            session.set_options(betta=2.0)
        with pytest.raises(ValueError, match=str(len(vertices))):
            session.set_key_frame_targets(KEY, targets(0.0)[:-1])
        with pytest.raises(ValueError, match="x 3"):
            session.set_key_frame_targets(KEY, targets(0.0)[:, :2])
        with pytest.raises(ValueError):
            session.set_key_frame_targets(KEY + 1, targets(0.0))

    with meshseq.ArapSession(cow, beta=1.0) as a, meshseq.ArapSession(cow, beta=1.0) as b:
        with_bad_calls = drag(a, rejected)
        without = drag(b, lambda session: None)
    np.testing.assert_array_equal(with_bad_calls.view(np.uint64), without.view(np.uint64))


def test_stats_report_the_beta_a_relative_beta_resolved_to(meshseq, cow):
    top, bottom, shift = _cow_edit(cow)
    rest = cow.positions[KEY]
    vertices = np.concatenate([top, bottom])
    targets = np.concatenate([rest[top] + [shift, 0, 0], rest[bottom]])

    def edit(**options):
        with meshseq.ArapSession(cow, **options) as session:
            session.set_window(KEY - 1, KEY + 1)
            session.add_key_frame_handles(KEY, vertices, targets)
            stats = session.deform()
            return stats, session.positions

    relative, by_ratio = edit(beta_relative=0.5)
    assert relative.beta > 0.0 and relative.beta != 1.0
    # The resolved beta, given as such, is the same edit, bit for bit.
    absolute, given = edit(beta=relative.beta)
    assert absolute.beta == relative.beta
    np.testing.assert_array_equal(by_ratio.view(np.uint64), given.view(np.uint64))
