"""Handles are released deterministically and when garbage collected: 1000
of each kind created and dropped leave the resident set size where it was."""

import gc

import numpy as np

from conftest import octahedron


def _rss_kib():
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    import resource

    return pages * resource.getpagesize() // 1024


def _churn(meshseq, f, x, n, use_with):
    for j in range(n):
        if use_with:
            with meshseq.Sequence(f, x) as seq, meshseq.Laplacian(seq) as lap, \
                    meshseq.Factor(lap, alpha=1.0) as fac, meshseq.ArapSession(seq) as s:
                fac.solve(np.ones(lap.n))
                s.add_key_frame_handles(1, [0], [[1.2, 0, 0]])
        else:
            # Dropped without close(): released by the garbage collector.
            seq = meshseq.Sequence(f, x)
            lap = meshseq.Laplacian(seq)
            fac = meshseq.Factor(lap, alpha=1.0)
            s = meshseq.ArapSession(seq)
            s.add_key_frame_handles(1, [0], [[1.2, 0, 0]])
            fac.solve(np.ones(lap.n))
            del seq, lap, fac, s


def test_1000_handles_of_each_kind_leave_rss_stable(meshseq):
    f, x = octahedron(k=4)
    for use_with in (True, False):
        _churn(meshseq, f, x, 200, use_with)  # warm-up: allocator pools, caches
        gc.collect()
        before = _rss_kib()
        _churn(meshseq, f, x, 1000, use_with)
        gc.collect()
        grown = _rss_kib() - before
        # A leak of one sequence, Laplacian, factor and session per round
        # would be several KiB each time, megabytes over 1000 rounds.
        assert grown < 1024, f"RSS grew by {grown} KiB (with={use_with})"



def test_spectra_and_smoothed_sequences_are_released(meshseq):
    """Their C objects are freed by close(), a with block, or as soon as the
    last reference goes (no reference cycle through a progress callable)."""
    import weakref

    f, x = octahedron(k=4)
    seq = meshseq.Sequence(f, x)
    lap = meshseq.Laplacian(seq)
    with meshseq.Spectrum(lap, 2, block_size=1, progress=lambda p: None) as s, \
            seq.smoothed(progress=lambda p: None) as out:
        fins = [s._finalizer, out._finalizer]
        assert all(fin.alive for fin in fins)
    assert s.closed and out.closed and not any(fin.alive for fin in fins)

    s = meshseq.Spectrum(lap, 2, block_size=1, progress=lambda p: None)
    out = seq.smoothed(progress=lambda p: None)
    fins = [s._finalizer, out._finalizer]
    refs = [weakref.ref(s), weakref.ref(out)]
    del s, out  # freed at once by reference counting, no collection needed
    assert not any(r() for r in refs) and not any(fin.alive for fin in fins)
