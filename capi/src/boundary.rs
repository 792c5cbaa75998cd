//! The panic boundary: every entry point runs its body through [`call`] or
//! [`call_on`], which turn errors into status codes (recording the message)
//! and caught panics into `MESHSEQ_ERR_INTERNAL`, poisoning the handle.

use std::any::Any;
use std::cell::{Cell, UnsafeCell};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Once;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use crate::error::{Error, Result};
use crate::last_error;
use crate::status::*;

/// [`Handle::state`] while a changing call runs; below it, the number of
/// reading calls running.
const WRITER: usize = usize::MAX;

/// An opaque handle's state shared by all handle kinds: the value, a poison
/// flag set when a panic escaped an operation on it, and a busy state that
/// turns overlapping calls which would alias a changing one (re-entry from a
/// progress callback, a second thread) into `MESHSEQ_ERR_BUSY`.
pub(crate) struct Handle<T> {
    value: UnsafeCell<T>,
    poisoned: AtomicBool,
    /// 0: idle; [`WRITER`]: a changing call runs; else the number of reading
    /// calls running.
    state: AtomicUsize,
}

// SAFETY: the value is only reached through `call_on` (shared access, while
// no changing call runs) and `call_on_mut` (exclusive access, while no other
// call runs), both enforced by `state`; `T: Send + Sync` makes sharing and
// moving it between threads sound.
unsafe impl<T: Send + Sync> Sync for Handle<T> {}

impl<T> Handle<T> {
    pub(crate) fn new(value: T) -> Self {
        Handle {
            value: UnsafeCell::new(value),
            poisoned: AtomicBool::new(false),
            state: AtomicUsize::new(0),
        }
    }

    /// Registers a reading call; `None` while a changing call runs.
    fn enter_shared(&self) -> Option<Entered<'_>> {
        let mut n = self.state.load(Ordering::Acquire);
        loop {
            if n >= WRITER - 1 {
                return None;
            }
            match self
                .state
                .compare_exchange_weak(n, n + 1, Ordering::Acquire, Ordering::Acquire)
            {
                Ok(_) => {
                    return Some(Entered {
                        state: &self.state,
                        exclusive: false,
                    });
                }
                Err(now) => n = now,
            }
        }
    }

    /// Registers a changing call; `None` while any other call runs.
    fn enter_exclusive(&self) -> Option<Entered<'_>> {
        self.state
            .compare_exchange(0, WRITER, Ordering::Acquire, Ordering::Acquire)
            .ok()
            .map(|_| Entered {
                state: &self.state,
                exclusive: true,
            })
    }
}

/// A running call on a handle; dropping it ends the call.
struct Entered<'a> {
    state: &'a AtomicUsize,
    exclusive: bool,
}

impl Drop for Entered<'_> {
    fn drop(&mut self) {
        if self.exclusive {
            self.state.store(0, Ordering::Release);
        } else {
            self.state.fetch_sub(1, Ordering::Release);
        }
    }
}

/// Access to the [`Handle`] inside an opaque C handle type.
pub(crate) trait Opaque {
    type Inner;
    /// The handle's name in messages ("sequence", "laplacian", ...).
    const NAME: &'static str;
    fn handle(&self) -> &Handle<Self::Inner>;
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

thread_local! {
    /// Depth of entry points running on this thread (callbacks may nest them).
    static INSIDE: Cell<usize> = const { Cell::new(0) };
}

/// Marks this thread as running library code while it lives.
struct Inside;

impl Inside {
    fn new() -> Inside {
        INSIDE.with(|d| d.set(d.get() + 1));
        Inside
    }
}

impl Drop for Inside {
    fn drop(&mut self) {
        INSIDE.with(|d| d.set(d.get().saturating_sub(1)));
    }
}

/// Whether a panic on the current thread comes from library code: an entry
/// point runs on it, or it is one of the library's worker threads.
fn panicking_inside() -> bool {
    INSIDE.with(Cell::get) > 0
        || std::thread::current()
            .name()
            .is_some_and(|n| n.starts_with(crate::threads::THREAD_PREFIX))
}

/// Installs (once) a panic hook that keeps the library's panics off the
/// host's stderr: the boundary reports them through the last error message.
/// Panics elsewhere in the process go to the hook that was there before.
fn install_panic_hook() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !panicking_inside() {
                previous(info);
            }
        }));
    });
}

fn fail(error: &Error) -> meshseq_status {
    last_error::set(error);
    error.status()
}

/// Runs `body` for entry point `entry` (a fallible call without a handle).
pub(crate) fn call(entry: &'static str, body: impl FnOnce() -> Result) -> meshseq_status {
    guarded(entry, None, body)
}

/// Records and returns `MESHSEQ_ERR_BUSY` for a call on a handle that is
/// inside another call.
fn busy(entry: &str, name: &str) -> meshseq_status {
    last_error::set_message(&busy_message(entry, name));
    MESHSEQ_ERR_BUSY
}

fn busy_message(entry: &str, name: &str) -> String {
    format!(
        "{entry}: the {name} is busy: another call on it is running (re-entered from its \
         progress callback, or made from a second thread); nothing was changed"
    )
}

/// Runs `body` on the handle behind `ptr` for entry point `entry`: NULL and
/// poisoned handles are refused, and so is a handle a changing call runs on
/// (`MESHSEQ_ERR_BUSY`); a panic poisons the handle.
pub(crate) fn call_on<H: Opaque>(
    entry: &'static str,
    ptr: *const H,
    body: impl FnOnce(&H::Inner) -> Result,
) -> meshseq_status {
    // SAFETY: the caller passes NULL or a pointer obtained from this library's
    // constructor for `H` and not yet freed (the documented contract); only a
    // shared reference is made, and the value inside is reached through the
    // busy state alone.
    let Some(h) = (unsafe { ptr.as_ref() }) else {
        return null_argument(entry, H::NAME);
    };
    let handle = h.handle();
    let Some(_entered) = handle.enter_shared() else {
        return busy(entry, H::NAME);
    };
    guarded(entry, Some((H::NAME, &handle.poisoned)), || {
        // SAFETY: `_entered` registers this call as a reader: no changing call
        // (the only place a `&mut` to the value is made) runs until it ends.
        body(unsafe { &*handle.value.get() })
    })
}

/// As [`call_on`] for calls that change the handle (`ptr` is `*mut`): any
/// other call on the handle running meanwhile — from a progress callback of
/// this one, or from another thread — makes this one `MESHSEQ_ERR_BUSY`, and
/// this one makes the later ones busy.
pub(crate) fn call_on_mut<H: Opaque>(
    entry: &'static str,
    ptr: *mut H,
    body: impl FnOnce(&mut H::Inner) -> Result,
) -> meshseq_status {
    // SAFETY: as in `call_on`: a shared reference to a live handle.
    let Some(h) = (unsafe { ptr.cast_const().as_ref() }) else {
        return null_argument(entry, H::NAME);
    };
    let handle = h.handle();
    let Some(_entered) = handle.enter_exclusive() else {
        return busy(entry, H::NAME);
    };
    guarded(entry, Some((H::NAME, &handle.poisoned)), || {
        // SAFETY: `_entered` registers this call as the only one running on
        // the handle until it ends, so this is the only reference to the value.
        body(unsafe { &mut *handle.value.get() })
    })
}

/// Frees the handle behind `ptr` (from `Box::into_raw`; NULL: nothing)
/// for entry point `entry`, unless a call on it is running: then it is left
/// alone (alive rather than freed under that call) and the error says so.
pub(crate) fn free_handle<H: Opaque>(entry: &str, ptr: *mut H) -> Result {
    // SAFETY: as in `call_on`: NULL or a live handle.
    let Some(h) = (unsafe { ptr.cast_const().as_ref() }) else {
        return Ok(());
    };
    let Some(entered) = h.handle().enter_exclusive() else {
        return Err(Error::new(MESHSEQ_ERR_BUSY, busy_message(entry, H::NAME)));
    };
    // The handle is gone with the call: nothing may reset its state.
    std::mem::forget(entered);
    crate::raw::free(ptr);
    Ok(())
}

/// The panic boundary of every entry point. `handle` is the name and poison
/// flag of the handle the call works on, if any: a poisoned handle refuses
/// the call, and a panic poisons it.
fn guarded(
    entry: &'static str,
    handle: Option<(&str, &AtomicBool)>,
    body: impl FnOnce() -> Result,
) -> meshseq_status {
    install_panic_hook();
    let _inside = Inside::new();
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
