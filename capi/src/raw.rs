//! Conversions between raw C arguments and Rust values: the only place where
//! caller pointers become slices. Each function states the contract it relies on.

use std::mem::size_of;

use crate::error::{Error, Result, checked_mul};
use crate::status::*;
use crate::versioned::{Versioned, check_size};

/// Refuses arrays whose byte size exceeds `isize::MAX` (no Rust slice, and
/// no real allocation, can be that large).
fn check_byte_size<T>(len: usize, name: &str) -> Result<()> {
    let bytes = checked_mul(len, size_of::<T>(), name)?;
    if bytes > isize::MAX as usize {
        return Err(Error::new(
            MESHSEQ_ERR_SIZE_OVERFLOW,
            format!(
                "`{name}`: {len} elements of {} bytes exceed the largest possible array",
                size_of::<T>()
            ),
        ));
    }
    Ok(())
}

/// The `len` elements at `ptr` (argument `name`), NULL refused unless `len == 0`.
pub(crate) fn slice<'a, T>(ptr: *const T, len: usize, name: &str) -> Result<&'a [T]> {
    if len == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(Error::null(name));
    }
    check_byte_size::<T>(len, name)?;
    // SAFETY: the documented contract of every entry point is that a non-NULL
    // array argument points to at least `len` initialised elements that stay
    // valid and unmodified for the duration of the call; `len * size_of::<T>()`
    // was checked not to exceed `isize::MAX`.
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// The `len` writable elements at `ptr` (argument `name`).
pub(crate) fn slice_mut<'a, T>(ptr: *mut T, len: usize, name: &str) -> Result<&'a mut [T]> {
    if len == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(Error::null(name));
    }
    check_byte_size::<T>(len, name)?;
    // SAFETY: as for `slice`, and the caller guarantees exclusive access to
    // the buffer during the call (it is an output argument).
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
}

/// Copies `src` into the caller buffer `dst` of capacity `cap` elements;
/// `MESHSEQ_ERR_BUFFER_TOO_SMALL` (buffer untouched) when it does not fit.
pub(crate) fn copy_out<T: Copy>(src: &[T], dst: *mut T, cap: usize, name: &str) -> Result<()> {
    if cap < src.len() {
        return Err(Error::buffer_too_small(format!(
            "`{name}` holds {cap} elements, {} are needed",
            src.len()
        )));
    }
    slice_mut(dst, src.len(), name)?.copy_from_slice(src);
    Ok(())
}

/// As [`copy_out`], rounding doubles to floats.
pub(crate) fn copy_out_f32(src: &[f64], dst: *mut f32, cap: usize, name: &str) -> Result<()> {
    if cap < src.len() {
        return Err(Error::buffer_too_small(format!(
            "`{name}` holds {cap} elements, {} are needed",
            src.len()
        )));
    }
    let out = slice_mut(dst, src.len(), name)?;
    out.iter_mut().zip(src).for_each(|(o, &x)| *o = x as f32);
    Ok(())
}

/// The `struct_size` a caller set in the struct at `ptr` (`None` for NULL).
/// `T` must start with a `size_t struct_size` field.
pub(crate) fn struct_size<T>(ptr: *const T) -> Option<usize> {
    // SAFETY: a non-NULL pointer to an options or stats struct points to a
    // struct whose first field, `size_t struct_size`, the caller initialised
    // (the documented contract of every such argument).
    (!ptr.is_null()).then(|| unsafe { ptr.cast::<usize>().read_unaligned() })
}

/// Writes `value` through the out-pointer `ptr` (argument `name`).
pub(crate) fn write<T>(ptr: *mut T, value: T, name: &str) -> Result<()> {
    if ptr.is_null() {
        return Err(Error::null(name));
    }
    // SAFETY: a non-NULL out-pointer argument points to writable storage for
    // one `T` (the documented contract).
    unsafe { ptr.write(value) };
    Ok(())
}

/// Writes `value` through `ptr` when it is not NULL (optional out-arguments).
pub(crate) fn write_optional<T>(ptr: *mut T, value: T) {
    if !ptr.is_null() {
        // SAFETY: as in `write`.
        unsafe { ptr.write(value) };
    }
}

/// Reads an options struct (see [`versioned`](crate::versioned)): NULL gives
/// `default`; an older, smaller struct keeps the defaults of the fields it
/// lacks; a size that is not a field boundary, or larger than this library's
/// struct, is refused.
pub(crate) fn options<T: Versioned>(ptr: *const T, default: T, name: &str) -> Result<T> {
    if ptr.is_null() {
        return Ok(default);
    }
    let size = struct_size(ptr).unwrap_or(0);
    check_size::<T>(size, name)?;
    let mut out = default;
    // SAFETY: `size` bytes of the caller's struct are readable (its own
    // struct_size says so), `size <= size_of::<T>()` (a valid size) so they fit
    // in `out`, and `T` accepts any byte pattern (`Versioned`: integer, float
    // and pointer fields only).
    unsafe {
        std::ptr::copy_nonoverlapping(ptr.cast::<u8>(), (&raw mut out).cast::<u8>(), size);
    }
    Ok(out)
}

/// The `struct_size` of an output struct at `ptr` (argument `name`), checked:
/// what [`write_versioned`] will write. NULL gives this library's size.
pub(crate) fn output_size<T: Versioned>(ptr: *const T, name: &str) -> Result<usize> {
    let size = struct_size(ptr).unwrap_or(size_of::<T>());
    check_size::<T>(size, name)?;
    Ok(size)
}

/// Writes the first `size` bytes of `value` (a size from [`output_size`])
/// through `ptr` when it is not NULL; the caller's `struct_size` is kept.
pub(crate) fn write_versioned<T: Versioned>(ptr: *mut T, value: &T, size: usize) {
    if ptr.is_null() {
        return;
    }
    debug_assert!(size >= size_of::<usize>() && size <= size_of::<T>());
    // SAFETY: the caller's struct has `size` writable bytes (its struct_size,
    // checked by `output_size`, says so); we write bytes 8..size of `value`
    // (after the struct_size field, which stays the caller's) and no more.
    unsafe {
        std::ptr::copy_nonoverlapping(
            (value as *const T).cast::<u8>().add(size_of::<usize>()),
            ptr.cast::<u8>().add(size_of::<usize>()),
            size - size_of::<usize>(),
        );
    }
}

/// The NUL-terminated UTF-8 string at `ptr` (argument `name`).
pub(crate) fn c_str<'a>(ptr: *const std::ffi::c_char, name: &str) -> Result<&'a str> {
    if ptr.is_null() {
        return Err(Error::null(name));
    }
    // SAFETY: a non-NULL string argument is NUL-terminated and valid for the call.
    let s = unsafe { std::ffi::CStr::from_ptr(ptr) };
    s.to_str()
        .map_err(|_| Error::invalid_argument(format!("`{name}` is not valid UTF-8")))
}

/// Takes back ownership of a handle made by `Box::into_raw` (NULL: nothing).
pub(crate) fn free<T>(ptr: *mut T) {
    if !ptr.is_null() {
        // SAFETY: `ptr` came from `Box::into_raw` in this library's
        // constructor and is freed once (the documented contract of `_free`).
        drop(unsafe { Box::from_raw(ptr) });
    }
}

/// Refuses an input array `a` (`a_len` doubles) and an output array `b`
/// (`b_len` doubles) that overlap: a Rust `&[f64]` and `&mut [f64]` to the
/// same memory are not allowed.
pub(crate) fn check_disjoint(
    (a, a_len, a_name): (*const f64, usize, &str),
    (b, b_len, b_name): (*const f64, usize, &str),
) -> Result<()> {
    let (a0, b0) = (a as usize, b as usize);
    let end = |start: usize, len: usize, name: &str| {
        len.checked_mul(size_of::<f64>())
            .and_then(|bytes| start.checked_add(bytes))
            .ok_or_else(|| {
                Error::new(
                    MESHSEQ_ERR_SIZE_OVERFLOW,
                    format!(
                        "`{name}`: {len} doubles from address {start:#x} wrap around the \
                         address space (the count is too large)"
                    ),
                )
            })
    };
    let a1 = if a_len > 0 {
        end(a0, a_len, a_name)?
    } else {
        a0
    };
    let b1 = if b_len > 0 {
        end(b0, b_len, b_name)?
    } else {
        b0
    };
    if a_len > 0 && b_len > 0 && a0 < b1 && b0 < a1 {
        return Err(Error::invalid_argument(format!(
            "`{a_name}` and `{b_name}` overlap"
        )));
    }
    Ok(())
}

/// Refuses a non-finite entry of the input array `values` (argument `name`,
/// column-major with `rows` rows), naming it.
pub(crate) fn check_finite_input(values: &[f64], rows: usize, name: &str) -> Result<()> {
    match values.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(p) => Err(Error::invalid_argument(format!(
            "`{name}`[{p}] (row {}, column {}) is {}: inputs must be finite",
            p % rows.max(1),
            p / rows.max(1),
            values[p]
        ))),
    }
}

/// Computes into a scratch buffer of `len` doubles with `f`, then copies it
/// to `out` only when every entry is finite (`MESHSEQ_ERR_NON_FINITE_RESULT`,
/// naming the first, otherwise; `out` untouched).
pub(crate) fn finite_into(
    out: &mut [f64],
    rows: usize,
    name: &str,
    f: impl FnOnce(&mut [f64]) -> Result<()>,
) -> Result<()> {
    let mut scratch = Vec::new();
    scratch.try_reserve_exact(out.len())?;
    scratch.resize(out.len(), 0.0);
    f(&mut scratch)?;
    if let Some(p) = scratch.iter().position(|x| !x.is_finite()) {
        return Err(Error::new(
            MESHSEQ_ERR_NON_FINITE_RESULT,
            format!(
                "`{name}`[{p}] (row {}, column {}) would be {}: the result overflows double \
                 precision (inputs too large for this matrix); nothing was written",
                p % rows.max(1),
                p / rows.max(1),
                scratch[p]
            ),
        ));
    }
    out.copy_from_slice(&scratch);
    Ok(())
}
