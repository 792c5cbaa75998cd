"""Every status becomes an exception with its name and the library's message;
bad arrays are TypeError / ValueError before the library is called."""

import numpy as np
import pytest

from conftest import octahedron


def test_every_status_has_a_class_named_like_the_library(meshseq):
    from meshseq import _library, errors

    lib = _library.lib()
    unknown = lib.meshseq_status_str(12345).decode()
    for code, cls in errors.BY_STATUS.items():
        assert issubclass(cls, meshseq.MeshseqError)
        assert cls.status_name.startswith("MESHSEQ_ERR_")
        assert lib.meshseq_status_str(code).decode() != unknown, cls.status_name
        assert getattr(meshseq, cls.__name__) is cls
    assert lib.meshseq_status_str(0).decode() != unknown


def test_the_table_covers_every_status_of_the_header(meshseq):
    import re
    from pathlib import Path

    from meshseq import errors

    header = (Path(__file__).resolve().parents[3] / "include" / "meshseq.h").read_text()
    declared = {
        int(code): name
        for name, code in re.findall(r"#define (MESHSEQ_ERR_\w+) (\d+)", header)
    }
    assert declared, "no status codes found in include/meshseq.h"
    known = {code: cls.status_name for code, cls in errors.BY_STATUS.items()}
    assert known == declared


def test_validation_errors_carry_status_and_message(meshseq):
    f, x = octahedron()
    # A third triangle on the edge (0, 2).
    with pytest.raises(meshseq.MeshseqError) as info:
        meshseq.Sequence(np.vstack([f, [[0, 2, 3]]]), x)
    e = info.value
    assert isinstance(e, meshseq.NonManifoldEdgeError) and isinstance(e, ValueError)
    assert e.status == 24 and e.status_name == "MESHSEQ_ERR_NON_MANIFOLD_EDGE"
    assert "edge" in e.message and e.message in str(e)

    nan = x.copy()
    nan[1, 4, 2] = np.nan
    with pytest.raises(meshseq.NonFinitePositionError, match="frame 1"):
        meshseq.Sequence(f, nan)
    with pytest.raises(meshseq.TimesNotIncreasingError):
        meshseq.Sequence(f, x, times=[0.0, 2.0, 1.0])
    with pytest.raises(meshseq.TooFewFramesError):
        meshseq.Sequence(f, x[:1])
    with pytest.raises(meshseq.IndexOutOfRangeError):
        meshseq.Sequence(np.where(f == 5, 9, f), x)


def test_bad_arrays_are_type_and_value_errors(meshseq):
    f, x = octahedron()
    with pytest.raises(TypeError, match="float32 or float64"):
        meshseq.Sequence(f, x.astype(np.int64))
    with pytest.raises(TypeError, match="integers"):
        meshseq.Sequence(f.astype(np.float64), x)
    with pytest.raises(ValueError, match="K x V x 3"):
        meshseq.Sequence(f, x.reshape(3, -1))
    with pytest.raises(ValueError, match="times"):
        meshseq.Sequence(f, x, times=[0, 1])
    # Any layout is accepted: a Fortran-ordered float32 copy gives the same sequence.
    s = meshseq.Sequence(f, np.asfortranarray(x.astype(np.float32)))
    np.testing.assert_array_equal(s.positions, x.astype(np.float32).astype(np.float64))
    np.testing.assert_array_equal(s.triangles, f)


def test_call_errors_map_to_exceptions(meshseq, tmp_path):
    f, x = octahedron()
    seq = meshseq.Sequence(f, x)
    with pytest.raises(meshseq.InvalidArgumentError, match="beta"):
        meshseq.Laplacian(seq, beta=-1.0)
    with pytest.raises(ValueError, match="weighting"):
        meshseq.Laplacian(seq, weighting="nope")
    lap = meshseq.Laplacian(seq)
    with pytest.raises(meshseq.NotPositiveDefiniteError):
        meshseq.Factor(lap, alpha=0.0)  # -W alone is singular (constants)
    with pytest.raises(meshseq.InvalidArgumentError):
        meshseq.Factor(lap, alpha=1.0, free=[3, 1])
    session = meshseq.ArapSession(seq)
    with pytest.raises(meshseq.InvalidArgumentError):
        session.set_window(2, 1)
    with pytest.raises(meshseq.InvalidArgumentError):
        session.add_key_frame_handles(7, [0], [[0, 0, 0]])
    session.set_window(0, 1)
    session.add_key_frame_handles(2, [0], [[2, 0, 0]])
    with pytest.raises(meshseq.InvalidArgumentError, match="window"):
        session.deform()

    (tmp_path / "a.obj").write_text("v 0 0 0\nv 1 0 0\nf 1 2 x\n")
    with pytest.raises(meshseq.ParseError) as info:
        meshseq.read_obj_dir(tmp_path)
    assert "a.obj:3" in info.value.message
    with pytest.raises(meshseq.IoError):
        meshseq.read_obj_dir(tmp_path / "missing")


def test_closed_handles_refuse_work(meshseq):
    f, x = octahedron()
    with meshseq.Sequence(f, x) as seq:
        lap = meshseq.Laplacian(seq)
    assert seq.closed
    with pytest.raises(ValueError, match="closed"):
        seq.n_frames
    with pytest.raises(ValueError, match="closed"):
        meshseq.Laplacian(seq)
    # Objects built from a closed sequence stay valid.
    assert lap.n == 18
    lap.close()
    lap.close()  # idempotent
    assert repr(lap) == "<meshseq.Laplacian (closed)>"
