//! The library's one call into C: METIS's nested dissection
//! (`METIS_NodeND`), serialised process-wide. This is the only module of the
//! crate allowed `unsafe` code; its contract is stated at the call.
#![allow(unsafe_code)]

use std::sync::Mutex;

/// Serialises every `METIS_NodeND` call in the process. METIS (through
/// GKlib) keeps its random-number state in C globals that each call reseeds
/// and then draws from, so two concurrent calls race on them: undefined
/// behaviour, and orderings (hence fill and the solve's rounding) that depend
/// on how the threads interleave. The lock makes every call see only its own
/// seed. Orderings are computed once per analysis, so contention is small.
static METIS_LOCK: Mutex<()> = Mutex::new(());

/// The one call into C: `METIS_NodeND` on a validated CSR graph.
pub(super) fn node_nd(
    xadj: &mut [i32],
    adj: &mut [i32],
    perm: &mut [i32],
    iperm: &mut [i32],
) -> i32 {
    let mut n = (xadj.len() - 1) as i32;
    assert!(perm.len() == n as usize && iperm.len() == n as usize);
    assert!(xadj[n as usize] as usize == adj.len());
    // The guarded state is METIS's, not the `()`: a panic elsewhere while the
    // lock was held (impossible here, nothing between lock and unlock panics)
    // would not leave it inconsistent, so a poisoned lock is simply taken.
    let _guard = METIS_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    // SAFETY: `xadj` has n+1 entries ending at `adj.len()`, every `adj` entry
    // is a vertex in 0..n (built by `free_graph`/`spatial_graph`), `perm` and
    // `iperm` have n entries; METIS only reads the graph and writes the two
    // permutations; null `vwgt`/`options` select unit weights and defaults.
    // METIS's global state is touched by this thread alone: `_guard` holds
    // METIS_LOCK for the whole call.
    unsafe {
        metis_sys::METIS_NodeND(
            &mut n,
            xadj.as_mut_ptr(),
            adj.as_mut_ptr(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            perm.as_mut_ptr(),
            iperm.as_mut_ptr(),
        )
    }
}
