//! The library's thread pool (set by meshseq_set_num_threads). Results never
//! depend on its size: the core only uses deterministic parallel patterns.

use std::sync::{Arc, RwLock};

use rayon::ThreadPool;

use crate::error::{Error, Result};
use crate::status::MESHSEQ_ERR_INTERNAL;

static POOL: RwLock<Option<Arc<ThreadPool>>> = RwLock::new(None);

/// Runs `f` on the library's pool (rayon's global pool until one is set).
pub(crate) fn install<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    let pool = POOL.read().map(|p| p.clone()).unwrap_or(None);
    match pool {
        Some(pool) => pool.install(f),
        None => f(),
    }
}

/// Replaces the pool by one with `n` threads (0: one per core).
pub(crate) fn set_num_threads(n: usize) -> Result<()> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .thread_name(|i| format!("meshseq-{i}"))
        .build()
        .map_err(|e| {
            Error::new(
                MESHSEQ_ERR_INTERNAL,
                format!("cannot start {n} threads: {e}"),
            )
        })?;
    let mut slot = POOL
        .write()
        .map_err(|_| Error::new(MESHSEQ_ERR_INTERNAL, "thread pool lock poisoned"))?;
    *slot = Some(Arc::new(pool));
    Ok(())
}

/// Number of threads parallel work uses now.
pub(crate) fn num_threads() -> usize {
    install(rayon::current_num_threads)
}
