//! The caller's opaque `user_data` argument of a progress callback, carried
//! to the library worker thread the callback runs on.

use std::ffi::c_void;

/// A caller's `user_data` pointer, handed back unchanged to its callback.
#[derive(Clone, Copy)]
pub(crate) struct UserData(pub(crate) *mut c_void);

// SAFETY: the library never dereferences the pointer; it only hands it back
// to the caller's callback, which the documentation of every callback type
// says may run on a library worker thread.
unsafe impl Send for UserData {}

impl UserData {
    /// The pointer, for the callback. (A method rather than the field, so
    /// that closures capture the whole `Send` value, not the raw pointer.)
    pub(crate) fn get(self) -> *mut c_void {
        self.0
    }
}
