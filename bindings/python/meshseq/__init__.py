"""meshseq: the space-time (3D+t) Laplace operator, its spectrum, space-time
smoothing and space-time ARAP editing of triangle-mesh animations, over the C
library ``libmeshseq.so`` (ctypes).

* :class:`Sequence` (``read_obj_dir``, ``read_cache``): a validated mesh
  sequence; :meth:`Sequence.smoothed` / :func:`smooth`: its space-time
  smoothed copy;
* :class:`Laplacian`: ``W``, ``L``, ``Delta_u`` (scipy.sparse) and the mass;
* :class:`Factor`: Cholesky solves with ``alpha M - W + diag(d)``;
* :class:`Spectrum`: the k smallest eigenpairs, coefficients, reconstruction,
  spectral filters, the heat-kernel signature;
* :class:`ArapSession`: space-time ARAP edits;
* point caches: ``read_point_cache``, ``write_mdd``, ``write_pc2``.

Arrays: positions are ``K x V x 3`` (frame-major), every ``V*K`` vector uses
the global index ``k*V + i`` of vertex ``i`` at frame ``k``. Every handle
(:class:`Sequence`, :class:`Laplacian`, :class:`Factor`, :class:`Spectrum`,
:class:`ArapSession`) is released by ``close()``, at the end of a ``with``
block, or when it is garbage collected. Every failure raises a
:class:`MeshseqError` subclass with the status name and the library's message.
A progress callable (``progress=``) returning a true value cancels the call
(:class:`CancelledError`); an exception it raises cancels it and is re-raised.

The library is found at ``load_library(path)``'s path, ``$MESHSEQ_LIBRARY``,
next to this package, or by the system loader.
"""

from ._library import load_library
from .arap import ArapSession, ArapStats, Progress, SetupProgress
from .errors import *  # noqa: F401,F403  (one class per status)
from .errors import MeshseqError
from .factor import Factor
from .laplacian import Laplacian
from .point_cache import PointCache, read_point_cache, write_mdd, write_pc2
from .sequence import Sequence, read_cache, read_obj_dir
from .smoothing import SmoothingProgress, smooth
from .spectrum import Spectrum, SpectrumProgress, SpectrumStats

__version__ = "0.1.0"


def library_version():
    """The loaded library's version string ``"MAJOR.MINOR.PATCH"``."""
    from . import _library

    return _library.lib().meshseq_version().decode()


def set_num_threads(n):
    """Worker threads of the library (0: one per core); results never depend on it."""
    from . import _library

    _library.check(_library.lib().meshseq_set_num_threads(int(n)))
