//! C structs that grow: every options and stats struct starts with
//! `size_t struct_size`, and new fields are only ever appended. One rule for
//! all of them (`C_API.md`): a caller's `struct_size` is valid when it ends on
//! a field boundary of a released layout, up to this library's own size. Each
//! released layout is a prefix of today's, so its field boundaries are those
//! of today's struct: the end of a field, or the start of the next one (the
//! end of the padding after a field). Option fields beyond the caller's size
//! keep their defaults; output fields beyond it are not written. Any other
//! size is `MESHSEQ_ERR_INVALID_ARGUMENT` naming the struct.

use std::mem::size_of;

use crate::error::{Error, Result};

/// A `repr(C)` struct whose first field is `size_t struct_size`, whose
/// fields are all integers, floats or pointers (any bytes are a valid value),
/// and which only ever grows by appending fields.
pub(crate) trait Versioned: Copy {
    /// The C name, for messages.
    const NAME: &'static str;
    /// `(offset, size)` of every field, in declaration order.
    fn fields() -> Vec<(usize, usize)>;
}

/// Declares the fields of a [`Versioned`] struct (in declaration order).
macro_rules! versioned {
    ($t:ident { $($field:ident),+ $(,)? }) => {
        impl $crate::versioned::Versioned for $t {
            const NAME: &'static str = stringify!($t);
            fn fields() -> Vec<(usize, usize)> {
                fn size<T, F>(_: fn(&T) -> &F) -> usize {
                    std::mem::size_of::<F>()
                }
                vec![$((std::mem::offset_of!($t, $field), size(|s: &$t| &s.$field))),+]
            }
        }
    };
}
pub(crate) use versioned;

/// Whether `size` is a valid `struct_size` for `T` (see the module docs).
pub(crate) fn is_valid_size<T: Versioned>(size: usize) -> bool {
    let fields = T::fields();
    size == size_of::<T>()
        || fields
            .iter()
            .any(|&(offset, len)| size == offset + len || (offset > 0 && size == offset))
}

/// Checks a caller's `struct_size` for `T` (argument `name`).
pub(crate) fn check_size<T: Versioned>(size: usize, name: &str) -> Result<()> {
    if is_valid_size::<T>(size) {
        return Ok(());
    }
    let boundaries: Vec<String> = boundaries::<T>().iter().map(usize::to_string).collect();
    Err(Error::invalid_argument(format!(
        "`{name}`.struct_size is {size}, which is not a field boundary of {} \
         (valid: {}; this library's struct is {} bytes: set it with sizeof or the \
         _options_default function)",
        T::NAME,
        boundaries.join(", "),
        size_of::<T>()
    )))
}

/// Every valid size of `T`, increasing.
fn boundaries<T: Versioned>() -> Vec<usize> {
    let mut b: Vec<usize> = T::fields()
        .iter()
        .flat_map(|&(offset, len)| [offset, offset + len])
        .filter(|&s| s > 0)
        .chain([size_of::<T>()])
        .collect();
    b.sort_unstable();
    b.dedup();
    b
}

#[cfg(test)]
mod tests {
    use super::*;

    #[repr(C)]
    #[derive(Clone, Copy)]
    struct Example {
        struct_size: usize,
        a: u32,
        b: f64,
        c: u32,
    }
    versioned!(Example {
        struct_size,
        a,
        b,
        c
    });

    #[test]
    fn sizes_on_field_boundaries_are_valid_and_no_other() {
        // struct_size 0..8, a 8..12, padding, b 16..24, c 24..28, padding to 32.
        let valid: Vec<usize> = (0..40).filter(|&s| is_valid_size::<Example>(s)).collect();
        assert_eq!(valid, [8, 12, 16, 24, 28, 32]);
        let e = check_size::<Example>(20, "opts").unwrap_err();
        assert!(
            e.message().contains("Example") && e.message().contains("20"),
            "{}",
            e.message()
        );
    }
}
