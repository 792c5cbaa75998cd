"""Ownership of a C handle: released exactly once, by ``close()``, by the
``with`` block's end, or when the Python object is garbage collected."""

import ctypes
import weakref


class Handle:
    """Base of the objects that own a C handle (``_ptr``, a ``c_void_p``)."""

    _free_name = None  # the C function releasing the handle

    def _own(self, ptr, free_fn):
        self._ptr = ptr
        self._finalizer = weakref.finalize(self, free_fn, ptr)

    def close(self):
        """Releases the C object now (idempotent); the object is unusable afterwards."""
        fin = getattr(self, "_finalizer", None)
        if fin is not None:
            fin()
        self._ptr = None

    @property
    def closed(self):
        """Whether :meth:`close` was called."""
        return getattr(self, "_ptr", None) is None

    def _handle(self):
        ptr = getattr(self, "_ptr", None)
        if ptr is None:
            raise ValueError(f"{type(self).__name__} is closed")
        return ptr

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def out_handle():
    """A ``c_void_p`` to receive a new handle."""
    return ctypes.c_void_p()
