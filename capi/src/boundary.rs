//! The panic boundary: every entry point runs its body through [`call`] or
//! [`call_on`], which turn errors into status codes (recording the message)
//! and caught panics into `MESHSEQ_ERR_INTERNAL`, poisoning the handle.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, Ordering};

use crate::error::{Error, Result};
use crate::last_error;
use crate::status::*;

/// An opaque handle's state shared by all handle kinds: the value and a
/// poison flag set when a panic escaped an operation on it.
pub(crate) struct Handle<T> {
    value: T,
    poisoned: AtomicBool,
}

impl<T> Handle<T> {
    pub(crate) fn new(value: T) -> Self {
        Handle {
            value,
            poisoned: AtomicBool::new(false),
        }
    }

    pub(crate) fn get(&self) -> &T {
        &self.value
    }
}

/// Access to the [`Handle`] inside an opaque C handle type.
pub(crate) trait Opaque {
    type Inner;
    /// The handle's name in messages ("sequence", "laplacian", ...).
    const NAME: &'static str;
    fn handle(&self) -> &Handle<Self::Inner>;
}

/// Mutable access, for handles used by one thread at a time (sessions).
pub(crate) trait OpaqueMut: Opaque {
    fn handle_mut(&mut self) -> &mut Handle<Self::Inner>;
}

#[cfg(test)]
thread_local! {
    static INJECTED_PANIC: std::cell::Cell<Option<&'static str>> = const { std::cell::Cell::new(None) };
}

/// Makes the next call of entry point `entry` on this thread panic inside
/// the boundary (`None` clears it). Compiled into the tests only.
#[cfg(test)]
pub(crate) fn inject_panic(entry: Option<&'static str>) {
    INJECTED_PANIC.with(|c| c.set(entry));
}

/// Where a test's injected panic fires: first thing inside the boundary.
#[cfg(test)]
fn fault_point(entry: &'static str) {
    if INJECTED_PANIC.with(|c| c.get()) == Some(entry) {
        INJECTED_PANIC.with(|c| c.set(None));
        panic!("injected panic in {entry}");
    }
}

#[cfg(not(test))]
fn fault_point(_entry: &'static str) {}

fn panic_text(payload: &(dyn Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("non-string panic payload")
}

fn fail(error: &Error) -> meshseq_status {
    last_error::set(error);
    error.status()
}

/// Runs `body` for entry point `entry` (a fallible call without a handle).
pub(crate) fn call(entry: &'static str, body: impl FnOnce() -> Result) -> meshseq_status {
    guarded(entry, None, body)
}

/// Runs `body` on the handle behind `ptr` for entry point `entry`: NULL and
/// poisoned handles are refused; a panic poisons the handle.
pub(crate) fn call_on<H: Opaque>(
    entry: &'static str,
    ptr: *const H,
    body: impl FnOnce(&H::Inner) -> Result,
) -> meshseq_status {
    // SAFETY: the caller passes NULL or a pointer obtained from this library's
    // constructor for `H` and not yet freed (the documented contract).
    let Some(h) = (unsafe { ptr.as_ref() }) else {
        return null_argument(entry, H::NAME);
    };
    let handle = h.handle();
    guarded(entry, Some((H::NAME, &handle.poisoned)), || {
        body(handle.get())
    })
}

/// As [`call_on`] for calls that change the handle (`ptr` is `*mut`): the
/// caller guarantees no other thread uses the handle during the call.
pub(crate) fn call_on_mut<H: OpaqueMut>(
    entry: &'static str,
    ptr: *mut H,
    body: impl FnOnce(&mut H::Inner) -> Result,
) -> meshseq_status {
    // SAFETY: the caller passes NULL or a live pointer from this library's
    // constructor for `H`, used by this thread alone during the call (the
    // documented threading contract of mutable handles).
    let Some(h) = (unsafe { ptr.as_mut() }) else {
        return null_argument(entry, H::NAME);
    };
    let Handle { value, poisoned } = h.handle_mut();
    guarded(entry, Some((H::NAME, &*poisoned)), || body(value))
}

/// The panic boundary of every entry point. `handle` is the name and poison
/// flag of the handle the call works on, if any: a poisoned handle refuses
/// the call, and a panic poisons it.
fn guarded(
    entry: &'static str,
    handle: Option<(&str, &AtomicBool)>,
    body: impl FnOnce() -> Result,
) -> meshseq_status {
    if let Some((name, poisoned)) = handle
        && poisoned.load(Ordering::Acquire)
    {
        last_error::set_message(&format!(
            "{entry}: the {name} was poisoned by an earlier internal error"
        ));
        return MESHSEQ_ERR_POISONED;
    }
    match catch_unwind(AssertUnwindSafe(|| {
        fault_point(entry);
        body()
    })) {
        Ok(Ok(())) => MESHSEQ_OK,
        Ok(Err(e)) => fail(&e),
        Err(payload) => {
            let text = panic_text(&*payload);
            let message = match handle {
                Some((name, poisoned)) => {
                    poisoned.store(true, Ordering::Release);
                    format!("internal error in {entry}: {text}; the {name} is now poisoned")
                }
                None => format!("internal error in {entry}: {text}"),
            };
            last_error::set_message(&message);
            MESHSEQ_ERR_INTERNAL
        }
    }
}

/// Records and returns `MESHSEQ_ERR_NULL_ARGUMENT` for argument `name`.
pub(crate) fn null_argument(entry: &str, name: &str) -> meshseq_status {
    last_error::set_message(&format!("{entry}: argument `{name}` is NULL"));
    MESHSEQ_ERR_NULL_ARGUMENT
}

/// The error for a NULL required argument `name` (inside a body).
pub(crate) fn null(name: &str) -> Error {
    Error::null(name)
}
