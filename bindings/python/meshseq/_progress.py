"""Progress callables as C callbacks: a true return value cancels the call, an
exception raised in the callable cancels it too and is re-raised afterwards."""

from . import _library as L
from .errors import CancelledError


class ProgressCallback:
    """The C callback (``c_callback``, of the ctypes type ``fn_type``) calling
    ``progress(convert(p.contents))``, or a NULL callback when ``progress`` is
    None. Pass the call's status to :meth:`check` afterwards. Keep this object
    alive during the call (ctypes frees the trampoline with it)."""

    def __init__(self, fn_type, progress, convert):
        self._raised = raised = []  # the closure holds the list, not self: no cycle
        if progress is None:
            self.c_callback = fn_type()
            return
        if not callable(progress):
            raise TypeError(f"progress must be callable or None, got {type(progress).__name__}")

        def trampoline(_user, p):
            try:
                return 1 if progress(convert(p.contents)) else 0
            except BaseException as e:  # re-raised by check()
                raised.append(e)
                return 1

        self.c_callback = fn_type(trampoline)

    @property
    def raised(self):
        """Whether the callable raised (its exception is re-raised by :meth:`check`)."""
        return bool(self._raised)

    def check(self, status):
        """Raises the callable's exception (chained to the cancellation it
        caused) if it raised one, else the status's exception (not 0)."""
        if self._raised:
            try:
                L.check(status)
            except CancelledError as cancelled:
                raise self._raised[0] from cancelled
            raise self._raised[0]
        L.check(status)
