//! The calling thread's last error message.

use std::cell::RefCell;
use std::ffi::CString;

use crate::error::Error;

thread_local! {
    static LAST: RefCell<CString> = RefCell::new(CString::default());
}

/// Records `error` as this thread's last failure.
pub(crate) fn set(error: &Error) {
    set_message(error.message());
}

/// Records a message as this thread's last failure (interior NULs replaced).
pub(crate) fn set_message(message: &str) {
    let text = CString::new(message.replace('\0', "\u{fffd}")).unwrap_or_default();
    LAST.with(|l| *l.borrow_mut() = text);
}

/// Runs `f` on this thread's last message (with its NUL terminator).
pub(crate) fn with<R>(f: impl FnOnce(&CString) -> R) -> R {
    LAST.with(|l| f(&l.borrow()))
}

/// A pointer to this thread's last message, valid until the next failing call
/// on this thread.
pub(crate) fn as_ptr() -> *const std::ffi::c_char {
    LAST.with(|l| l.borrow().as_ptr())
}
