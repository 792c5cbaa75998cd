//! The caller's opaque progress-callback argument, carried to the library's
//! worker threads.

use std::ffi::c_void;

/// A `user_data` pointer handed back to the caller's callback as is.
#[derive(Clone, Copy)]
pub(crate) struct UserData(pub(crate) *mut c_void);

// SAFETY: the library never dereferences the pointer; it only hands it back
// to the caller's callback, which the documentation says may run on a
// library worker thread.
unsafe impl Send for UserData {}

impl UserData {
    pub(crate) fn get(self) -> *mut c_void {
        self.0
    }
}
