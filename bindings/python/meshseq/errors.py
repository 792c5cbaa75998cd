"""Exceptions: one class per status code of the C ABI, all :class:`MeshseqError`.

Every failing call raises the class of its status, carrying ``status`` (the
code), ``status_name`` (e.g. ``"MESHSEQ_ERR_PARSE"``), ``description`` (the
library's text for the code) and ``message`` (the library's detail: which
face, frame or argument).
"""


class MeshseqError(Exception):
    """A failed meshseq call."""

    status = None
    status_name = None

    def __init__(self, status, description, message):
        self.status = status
        self.description = description
        self.message = message
        super().__init__(f"{self.status_name}: {message or description}")


# (code, name, class name, extra base)
_STATUSES = [
    (1, "MESHSEQ_ERR_NULL_ARGUMENT", "NullArgumentError", ValueError),
    (2, "MESHSEQ_ERR_INVALID_ARGUMENT", "InvalidArgumentError", ValueError),
    (3, "MESHSEQ_ERR_SIZE_OVERFLOW", "SizeOverflowError", OverflowError),
    (4, "MESHSEQ_ERR_OUT_OF_MEMORY", "OutOfMemoryError", MemoryError),
    (5, "MESHSEQ_ERR_INTERNAL", "InternalError", RuntimeError),
    (6, "MESHSEQ_ERR_POISONED", "PoisonedError", RuntimeError),
    (7, "MESHSEQ_ERR_BUFFER_TOO_SMALL", "BufferTooSmallError", ValueError),
    (8, "MESHSEQ_ERR_DIMENSION_MISMATCH", "DimensionMismatchError", ValueError),
    (20, "MESHSEQ_ERR_TOO_FEW_FRAMES", "TooFewFramesError", ValueError),
    (21, "MESHSEQ_ERR_INDEX_OUT_OF_RANGE", "IndexOutOfRangeError", ValueError),
    (22, "MESHSEQ_ERR_REPEATED_VERTEX", "RepeatedVertexError", ValueError),
    (23, "MESHSEQ_ERR_DUPLICATE_TRIANGLE", "DuplicateTriangleError", ValueError),
    (24, "MESHSEQ_ERR_NON_MANIFOLD_EDGE", "NonManifoldEdgeError", ValueError),
    (25, "MESHSEQ_ERR_ISOLATED_VERTEX", "IsolatedVertexError", ValueError),
    (26, "MESHSEQ_ERR_NON_FINITE_POSITION", "NonFinitePositionError", ValueError),
    (27, "MESHSEQ_ERR_NON_FINITE_TIME", "NonFiniteTimeError", ValueError),
    (28, "MESHSEQ_ERR_TIMES_NOT_INCREASING", "TimesNotIncreasingError", ValueError),
    (29, "MESHSEQ_ERR_ZERO_AREA_TRIANGLE", "ZeroAreaTriangleError", ValueError),
    (30, "MESHSEQ_ERR_COLLAPSING_TRIANGLE", "CollapsingTriangleError", ValueError),
    (40, "MESHSEQ_ERR_QUADRATURE_NOT_CONVERGED", "QuadratureNotConvergedError", RuntimeError),
    (41, "MESHSEQ_ERR_NOT_CONVERGED", "NotConvergedError", RuntimeError),
    (42, "MESHSEQ_ERR_NON_FINITE_RESULT", "NonFiniteResultError", ArithmeticError),
    (50, "MESHSEQ_ERR_NOT_POSITIVE_DEFINITE", "NotPositiveDefiniteError", ArithmeticError),
    (51, "MESHSEQ_ERR_UNANCHORED", "UnanchoredError", ValueError),
    (60, "MESHSEQ_ERR_CANCELLED", "CancelledError", RuntimeError),
    (70, "MESHSEQ_ERR_IO", "IoError", OSError),
    (71, "MESHSEQ_ERR_PARSE", "ParseError", ValueError),
    (72, "MESHSEQ_ERR_FRAME_MISMATCH", "FrameMismatchError", ValueError),
    (80, "MESHSEQ_ERR_BUSY", "BusyError", RuntimeError),
]

#: Status code -> exception class.
BY_STATUS = {}
__all__ = ["MeshseqError", "BY_STATUS", "error_for"]

for _code, _name, _cls_name, _base in _STATUSES:
    _cls = type(
        _cls_name,
        (MeshseqError, _base),
        {
            "status_name": _name,
            "__doc__": f"Raised for {_name} (status {_code}).",
            "__init__": MeshseqError.__init__,
            "__str__": MeshseqError.__str__,
        },
    )
    _cls.__module__ = "meshseq"
    globals()[_cls_name] = _cls
    BY_STATUS[_code] = _cls
    __all__.append(_cls_name)


class UnknownStatusError(MeshseqError):
    """A status code this binding does not know (a newer library)."""

    status_name = "MESHSEQ_ERR_UNKNOWN"


def error_for(status, description, message):
    """The exception for ``status`` with the library's ``description`` and ``message``."""
    cls = BY_STATUS.get(status, UnknownStatusError)
    e = cls(status, description, message)
    if cls is UnknownStatusError:
        e.status_name = f"MESHSEQ status {status}"
    return e
