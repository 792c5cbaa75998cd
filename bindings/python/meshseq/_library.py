"""Loading libmeshseq.so and declaring the C ABI (include/meshseq.h) to ctypes.

The library is found, in this order, at an explicit path given to
:func:`load_library`, at ``$MESHSEQ_LIBRARY``, next to this package
(``meshseq/libmeshseq.so``), or by the system loader (``libmeshseq.so.1``).
"""

import ctypes
import ctypes.util
import os
import threading

from . import errors

c_size_t = ctypes.c_size_t
c_uint32 = ctypes.c_uint32
c_int32 = ctypes.c_int32
c_double = ctypes.c_double
c_float = ctypes.c_float
c_char_p = ctypes.c_char_p
c_void_p = ctypes.c_void_p
P = ctypes.POINTER

ABI_VERSION = 1


class SequenceOptions(ctypes.Structure):
    _fields_ = [("struct_size", c_size_t), ("degenerate_policy", c_uint32)]


class LaplacianOptions(ctypes.Structure):
    _fields_ = [
        ("struct_size", c_size_t),
        ("beta", c_double),
        ("spatial_dual", c_uint32),
        ("quadrature", c_uint32),
        ("quadrature_tolerance", c_double),
        ("quadrature_nodes", c_uint32),
        ("degenerate_policy", c_uint32),
        ("weighting", c_uint32),
        ("gaussian_sigma", c_double),
        ("gaussian_radius", c_uint32),
    ]


class FactorOptions(ctypes.Structure):
    _fields_ = [
        ("struct_size", c_size_t),
        ("ordering", c_uint32),
        ("supernodal", c_uint32),
        ("parallel", c_uint32),
    ]


class System(ctypes.Structure):
    _fields_ = [
        ("struct_size", c_size_t),
        ("alpha", c_double),
        ("diagonal", P(c_double)),
        ("diagonal_indices", P(c_uint32)),
        ("diagonal_weights", P(c_double)),
        ("n_diagonal_entries", c_size_t),
        ("free", P(c_uint32)),
        ("n_free", c_size_t),
    ]


class ArapOptions(ctypes.Structure):
    _fields_ = [
        ("struct_size", c_size_t),
        ("beta", c_double),
        ("kappa", c_double),
        ("tolerance", c_double),
        ("max_iterations", c_uint32),
        ("anchor_roi_boundary", c_uint32),
        ("anchor_window_ends", c_uint32),
        ("time_mode", c_uint32),
        ("weighting", c_uint32),
        ("gaussian_sigma", c_double),
        ("gaussian_radius", c_uint32),
        ("objective_tolerance", c_double),
        ("warm_start", c_uint32),
        ("beta_relative", c_double),
        ("anderson_history", c_uint32),
    ]


class KeyFrameOptions(ctypes.Structure):
    _fields_ = [
        ("struct_size", c_size_t),
        ("method", c_uint32),
        ("sr_alpha", c_double),
    ]


class ArapProgress(ctypes.Structure):
    _fields_ = [
        ("iteration", c_size_t),
        ("energy", c_double),
        ("objective", c_double),
        ("max_change", c_double),
    ]


class ArapSetupProgress(ctypes.Structure):
    _fields_ = [
        ("stage", c_uint32),
        ("key_frame", c_size_t),
        ("done", c_size_t),
        ("total", c_size_t),
    ]


class ArapStats(ctypes.Structure):
    _fields_ = [
        ("struct_size", c_size_t),
        ("iterations", c_size_t),
        ("converged", c_uint32),
        ("energy", c_double),
        ("objective", c_double),
        ("constraint_residual", c_double),
        ("max_time_drift", c_double),
        ("kappa", c_double),
        ("factor_seconds", c_double),
        ("local_seconds", c_double),
        ("global_seconds", c_double),
        ("key_frame_seconds", c_double),
        ("stopped_by", c_uint32),
        ("key_frame_iterations", c_size_t),
        ("beta", c_double),
        ("anderson_accepted", c_size_t),
        ("anderson_rejected", c_size_t),
    ]


class SpectrumOptions(ctypes.Structure):
    _fields_ = [
        ("struct_size", c_size_t),
        ("k", c_size_t),
        ("sigma", c_double),
        ("tolerance", c_double),
        ("block_size", c_size_t),
        ("max_restarts", c_size_t),
    ]


class SpectrumProgress(ctypes.Structure):
    _fields_ = [
        ("steps", c_size_t),
        ("restarts", c_size_t),
        ("solves", c_size_t),
        ("converged", c_size_t),
        ("wanted", c_size_t),
        ("stage", c_uint32),
        ("done", c_size_t),
        ("total", c_size_t),
    ]


class SpectrumStats(ctypes.Structure):
    _fields_ = [
        ("struct_size", c_size_t),
        ("steps", c_size_t),
        ("restarts", c_size_t),
        ("solves", c_size_t),
        ("kernel_dimension", c_size_t),
        ("sigma", c_double),
        ("lambda_bound", c_double),
        ("max_residual", c_double),
        ("orthonormality_error", c_double),
        ("factor_seconds", c_double),
        ("solve_seconds", c_double),
        ("basis_seconds", c_double),
        ("total_seconds", c_double),
    ]


class SmoothingOptions(ctypes.Structure):
    _fields_ = [
        ("struct_size", c_size_t),
        ("strength", c_double),
        ("beta", c_double),
        ("iterations", c_uint32),
        ("reassemble", c_uint32),
        ("spatial_dual", c_uint32),
        ("degenerate_policy", c_uint32),
        ("restore_volume", c_uint32),
    ]


class SmoothingProgress(ctypes.Structure):
    _fields_ = [
        ("steps_done", c_size_t),
        ("steps_total", c_size_t),
        ("stage", c_uint32),
        ("done", c_size_t),
        ("total", c_size_t),
    ]


PROGRESS_FN = ctypes.CFUNCTYPE(c_int32, c_void_p, P(ArapProgress))
SETUP_PROGRESS_FN = ctypes.CFUNCTYPE(c_int32, c_void_p, P(ArapSetupProgress))
SPECTRUM_PROGRESS_FN = ctypes.CFUNCTYPE(c_int32, c_void_p, P(SpectrumProgress))
SMOOTHING_PROGRESS_FN = ctypes.CFUNCTYPE(c_int32, c_void_p, P(SmoothingProgress))

# Opaque handles are passed as void pointers.
_H = c_void_p
_PH = P(c_void_p)

_PROTOTYPES = {
    "meshseq_version": (c_char_p, []),
    "meshseq_abi_version": (c_uint32, []),
    "meshseq_status_str": (c_char_p, [c_int32]),
    "meshseq_last_error_message": (c_char_p, []),
    "meshseq_set_num_threads": (c_int32, [c_size_t]),
    "meshseq_get_num_threads": (c_int32, [P(c_size_t)]),
    # sequence
    "meshseq_sequence_options_default": (c_int32, [P(SequenceOptions)]),
    "meshseq_sequence_new_f64": (
        c_int32,
        [c_size_t, c_size_t, c_size_t, c_void_p, c_void_p, c_void_p, P(SequenceOptions), _PH],
    ),
    "meshseq_sequence_new_f32": (
        c_int32,
        [c_size_t, c_size_t, c_size_t, c_void_p, c_void_p, c_void_p, P(SequenceOptions), _PH],
    ),
    "meshseq_sequence_read_obj_dir": (c_int32, [c_char_p, c_void_p, P(SequenceOptions), _PH]),
    "meshseq_sequence_free": (None, [_H]),
    "meshseq_sequence_counts": (
        c_int32,
        [_H, P(c_size_t), P(c_size_t), P(c_size_t), P(c_size_t)],
    ),
    "meshseq_sequence_triangles": (c_int32, [_H, c_void_p, c_size_t]),
    "meshseq_sequence_edges": (c_int32, [_H, c_void_p, c_size_t]),
    "meshseq_sequence_frame_positions_f64": (c_int32, [_H, c_size_t, c_void_p, c_size_t]),
    "meshseq_sequence_times": (c_int32, [_H, c_void_p, c_size_t]),
    "meshseq_sequence_bounding_box": (c_int32, [_H, c_void_p, c_void_p]),
    # laplacian
    "meshseq_laplacian_options_default": (c_int32, [P(LaplacianOptions)]),
    "meshseq_laplacian_new": (c_int32, [_H, P(LaplacianOptions), _PH]),
    "meshseq_laplacian_free": (None, [_H]),
    "meshseq_laplacian_dims": (
        c_int32,
        [_H, P(c_size_t), P(c_size_t), P(c_size_t), P(c_size_t), P(c_size_t)],
    ),
    "meshseq_laplacian_export": (
        c_int32,
        [_H, c_uint32, c_uint32, c_void_p, c_size_t, c_void_p, c_size_t, c_void_p, c_size_t],
    ),
    "meshseq_laplacian_mass": (c_int32, [_H, c_void_p, c_size_t]),
    # factor
    "meshseq_factor_options_default": (c_int32, [P(FactorOptions)]),
    "meshseq_system_default": (c_int32, [P(System)]),
    "meshseq_factor_new": (c_int32, [_H, P(System), P(FactorOptions), _PH]),
    "meshseq_factor_free": (None, [_H]),
    "meshseq_factor_dims": (c_int32, [_H, P(c_size_t), P(c_size_t), P(c_size_t)]),
    "meshseq_factor_solve_into": (c_int32, [_H, c_void_p, c_void_p, c_size_t]),
    "meshseq_factor_held_rhs": (c_int32, [_H, c_void_p, c_void_p, c_size_t]),
    # arap
    "meshseq_arap_options_default": (c_int32, [P(ArapOptions)]),
    "meshseq_key_frame_options_default": (c_int32, [P(KeyFrameOptions)]),
    "meshseq_arap_new": (c_int32, [_H, P(ArapOptions), _PH]),
    "meshseq_arap_new_with_laplacian": (c_int32, [_H, P(ArapOptions), _PH]),
    "meshseq_arap_free": (None, [_H]),
    "meshseq_arap_set_options": (c_int32, [_H, P(ArapOptions)]),
    "meshseq_arap_set_region_of_interest": (c_int32, [_H, c_void_p, c_size_t]),
    "meshseq_arap_set_window": (c_int32, [_H, c_size_t, c_size_t]),
    "meshseq_arap_add_key_frame_handles_ex": (
        c_int32,
        [_H, c_size_t, c_void_p, c_void_p, c_size_t, P(KeyFrameOptions)],
    ),
    "meshseq_arap_add_key_frame_positions_f64": (c_int32, [_H, c_size_t, c_void_p]),
    "meshseq_arap_set_key_frame_targets": (c_int32, [_H, c_size_t, c_void_p, c_size_t]),
    "meshseq_arap_clear_key_frames": (c_int32, [_H]),
    "meshseq_arap_reset": (c_int32, [_H]),
    "meshseq_arap_deform": (c_int32, [_H, PROGRESS_FN, c_void_p, P(ArapStats)]),
    "meshseq_arap_deform_with_setup":
        (c_int32, [_H, PROGRESS_FN, SETUP_PROGRESS_FN, c_void_p, P(ArapStats)]),
    "meshseq_arap_history": (c_int32, [_H, c_void_p, c_void_p, c_size_t, P(c_size_t)]),
    "meshseq_arap_positions_f64": (c_int32, [_H, c_void_p, c_size_t]),
    # smoothing
    "meshseq_smoothing_options_default": (c_int32, [P(SmoothingOptions)]),
    "meshseq_smooth": (
        c_int32,
        [_H, P(SmoothingOptions), c_void_p, c_size_t, c_void_p, c_size_t,
         SMOOTHING_PROGRESS_FN, c_void_p, _PH],
    ),
    # spectrum
    "meshseq_spectrum_options_default": (c_int32, [P(SpectrumOptions)]),
    "meshseq_spectrum_new": (
        c_int32,
        [_H, P(SpectrumOptions), SPECTRUM_PROGRESS_FN, c_void_p, P(SpectrumStats), _PH],
    ),
    "meshseq_spectrum_free": (None, [_H]),
    "meshseq_spectrum_dims": (c_int32, [_H, P(c_size_t), P(c_size_t)]),
    "meshseq_spectrum_eigenvalues": (c_int32, [_H, c_void_p, c_size_t]),
    "meshseq_spectrum_eigenvectors": (c_int32, [_H, c_void_p, c_size_t]),
    "meshseq_spectrum_eigenvector": (c_int32, [_H, c_size_t, c_void_p, c_size_t]),
    "meshseq_spectrum_coefficients": (c_int32, [_H, c_void_p, c_size_t, c_void_p]),
    "meshseq_spectrum_reconstruct": (c_int32, [_H, c_void_p, c_size_t, c_void_p]),
    "meshseq_spectrum_filter": (c_int32, [_H, c_void_p, c_size_t, c_void_p, c_void_p]),
    "meshseq_spectrum_heat_kernel_signature": (c_int32, [_H, c_void_p, c_size_t, c_void_p]),
}

_lock = threading.Lock()
_lib = None


def _candidates(path):
    if path is not None:
        yield os.fspath(path)
        return
    env = os.environ.get("MESHSEQ_LIBRARY")
    if env:
        yield env
        return
    here = os.path.dirname(os.path.abspath(__file__))
    for name in ("libmeshseq.so", "libmeshseq.so.1", "libmeshseq.dylib", "meshseq.dll"):
        local = os.path.join(here, name)
        if os.path.exists(local):
            yield local
    yield "libmeshseq.so.1"
    found = ctypes.util.find_library("meshseq")
    if found:
        yield found


def load_library(path=None):
    """Loads (once) and returns the C library.

    ``path``: an explicit file name of ``libmeshseq.so``; when None, the
    library is looked up at ``$MESHSEQ_LIBRARY``, next to the package, then by
    the system loader. Raises ``OSError`` naming every place tried when none
    loads, or when the library's ABI version is not the one this binding was
    written for. A second call with another path after a successful load is
    an error (one process, one library).
    """
    global _lib
    with _lock:
        if _lib is not None:
            if path is not None and os.path.realpath(os.fspath(path)) != os.path.realpath(
                _lib._name
            ):
                raise OSError(f"meshseq: already loaded from {_lib._name}, not loading {path}")
            return _lib
        tried = []
        lib = None
        for candidate in _candidates(path):
            try:
                lib = ctypes.CDLL(candidate)
                break
            except OSError as e:
                tried.append(f"{candidate} ({e})")
        if lib is None:
            raise OSError(
                "meshseq: cannot load libmeshseq.so; set MESHSEQ_LIBRARY to its path. Tried: "
                + "; ".join(tried)
            )
        for name, (restype, argtypes) in _PROTOTYPES.items():
            fn = getattr(lib, name)
            fn.restype = restype
            fn.argtypes = argtypes
        abi = lib.meshseq_abi_version()
        if abi != ABI_VERSION:
            raise OSError(
                f"meshseq: {lib._name} has ABI version {abi}, this binding needs {ABI_VERSION}"
            )
        _lib = lib
        return lib


def lib():
    """The loaded library (loading it with the default search on first use)."""
    return _lib if _lib is not None else load_library()


def check(status):
    """Raises the :class:`meshseq.MeshseqError` subclass of ``status`` (not 0),
    with the calling thread's last error message."""
    if status != 0:
        l = lib()
        message = l.meshseq_last_error_message().decode("utf-8", "replace")
        raise errors.error_for(status, l.meshseq_status_str(status).decode(), message)


def defaults(struct_type, default_fn):
    """A ``struct_type`` filled by the library's ``*_default`` function.

    The function writes the library's own struct, which may be larger than
    this binding's (a newer library): it fills a large scratch buffer, of
    which this binding's prefix is kept, with ``struct_size`` set to it.
    """
    scratch = (ctypes.c_ubyte * 4096)()
    check(default_fn(ctypes.cast(scratch, P(struct_type))))
    out = struct_type()
    ctypes.memmove(ctypes.addressof(out), scratch, ctypes.sizeof(struct_type))
    out.struct_size = ctypes.sizeof(struct_type)
    return out
