//! The per-thread scratch of the dense kernels the factorisation calls.
//!
//! faer's dense matrix products (through `private-gemm`) pack their operands
//! into a buffer kept per thread, twice the size of the L3 cache (64 MiB
//! with a 32 MiB L3), allocated on the thread's first large product. That
//! allocation is infallible: when it fails, the process aborts, where
//! every allocation of the library itself fails with
//! [`ErrorKind::OutOfMemory`](crate::ErrorKind::OutOfMemory). A thread that
//! has made it once keeps it, so a pool whose threads prepare it when they
//! start, while memory is available, does not allocate it later.

use std::sync::OnceLock;

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, Par};

/// L3 size assumed when the system does not say (bytes).
const DEFAULT_L3_BYTES: usize = 32 << 20;

/// Operands of this many rows and columns are past faer's small-product
/// path (`16^3` multiply-adds), so their product goes through the packing
/// kernel and its buffer.
const PACKED_SIZE: usize = 17;

/// The bytes the scratch takes (twice the L3 cache, read from Linux's sysfs
/// or [`DEFAULT_L3_BYTES`]), plus a page of margin.
fn scratch_bytes() -> usize {
    static BYTES: OnceLock<usize> = OnceLock::new();
    *BYTES.get_or_init(|| 2 * l3_bytes().unwrap_or(DEFAULT_L3_BYTES) + 4096)
}

/// The largest level-3 cache of CPU 0, from
/// `/sys/devices/system/cpu/cpu0/cache/index*/{level,size}` (`size` as
/// `"32768K"`).
fn l3_bytes() -> Option<usize> {
    let dir = std::path::Path::new("/sys/devices/system/cpu/cpu0/cache");
    std::fs::read_dir(dir)
        .ok()?
        .filter_map(|entry| {
            let path = entry.ok()?.path();
            let level = std::fs::read_to_string(path.join("level")).ok()?;
            if level.trim() != "3" {
                return None;
            }
            parse_size(std::fs::read_to_string(path.join("size")).ok()?.trim())
        })
        .max()
}

/// `"32768K"`, `"32M"` or `"1024"` in bytes.
fn parse_size(text: &str) -> Option<usize> {
    let (digits, unit) = match text.as_bytes().last()? {
        b'K' => (&text[..text.len() - 1], 1 << 10),
        b'M' => (&text[..text.len() - 1], 1 << 20),
        b'G' => (&text[..text.len() - 1], 1 << 30),
        _ => (text, 1),
    };
    digits.parse::<usize>().ok()?.checked_mul(unit)
}

/// Makes the calling thread's dense-kernel scratch (see the module docs) if
/// the memory for it can be reserved now: checks that it can by reserving
/// that many bytes fallibly (and releasing them), then runs one small
/// product through the packing kernel, which allocates the thread's buffer.
/// Returns whether it did; `false` leaves the thread as it was. Meant for a
/// thread pool's start handler (the C library's pool calls it on each of
/// its threads). Calling it again on a prepared thread costs one product of
/// two 17 x 17 matrices.
pub fn prepare_dense_kernel_scratch() -> bool {
    let mut probe: Vec<u8> = Vec::new();
    if probe.try_reserve_exact(scratch_bytes()).is_err() {
        return false;
    }
    drop(probe);
    let a = Mat::<f64>::identity(PACKED_SIZE, PACKED_SIZE);
    let mut c = Mat::<f64>::zeros(PACKED_SIZE, PACKED_SIZE);
    matmul(
        c.as_mut(),
        Accum::Replace,
        a.as_ref(),
        a.as_ref(),
        1.0,
        Par::Seq,
    );
    // The product is the identity; reading it keeps the call.
    c[(PACKED_SIZE - 1, PACKED_SIZE - 1)] == 1.0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_as_sysfs_writes_them() {
        assert_eq!(parse_size("32768K"), Some(32 << 20));
        assert_eq!(parse_size("32M"), Some(32 << 20));
        assert_eq!(parse_size("1G"), Some(1 << 30));
        assert_eq!(parse_size("512"), Some(512));
        assert_eq!(parse_size("K"), None);
        assert_eq!(parse_size(""), None);
        assert!(scratch_bytes() >= 2 * (1 << 20));
    }

    #[test]
    fn a_thread_is_prepared() {
        assert!(prepare_dense_kernel_scratch());
        assert!(prepare_dense_kernel_scratch());
    }
}
