//! The library's thread pool (set by meshseq_set_num_threads). Results never
//! depend on its size: the core only uses deterministic parallel patterns.

use std::sync::{Arc, RwLock};

use rayon::ThreadPool;

use crate::error::{Error, Result};
use crate::status::{MESHSEQ_ERR_INTERNAL, MESHSEQ_ERR_INVALID_ARGUMENT};

/// Names of the library's worker threads start with this.
pub(crate) const THREAD_PREFIX: &str = "meshseq-";

/// meshseq_set_num_threads accepts at most this many threads per core.
pub(crate) const MAX_THREADS_PER_CORE: usize = crate::MESHSEQ_MAX_THREADS_PER_CORE;

static POOL: RwLock<Option<Arc<ThreadPool>>> = RwLock::new(None);

fn build(n: usize) -> Result<ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .thread_name(|i| format!("{THREAD_PREFIX}{i}"))
        // Each thread makes the dense kernels' scratch while memory is
        // available, so that the kernels never allocate it (infallibly) later.
        .start_handler(|_| {
            meshseq::prepare_dense_kernel_scratch();
        })
        .build()
        .map_err(|e| {
            Error::new(
                MESHSEQ_ERR_INTERNAL,
                format!("cannot start {n} threads: {e}"),
            )
        })
}

/// The library's pool, made with one thread per core on first use.
fn pool() -> Option<Arc<ThreadPool>> {
    if let Some(pool) = POOL.read().ok()?.as_ref() {
        return Some(pool.clone());
    }
    let mut slot = POOL.write().ok()?;
    if slot.is_none() {
        *slot = Some(Arc::new(build(0).ok()?));
    }
    slot.clone()
}

/// Runs `f` on the library's pool (on the calling thread if no pool can be
/// started).
pub(crate) fn install<R: Send>(f: impl FnOnce() -> R + Send) -> R {
    match pool() {
        Some(pool) => pool.install(f),
        None => f(),
    }
}

/// The number of cores (available parallelism; 1 when unknown).
fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// The largest thread count meshseq_set_num_threads accepts.
pub(crate) fn max_threads() -> usize {
    MAX_THREADS_PER_CORE * cores()
}

/// Replaces the pool by one with `n` threads (0: one per core); more than
/// [`max_threads`] is refused.
pub(crate) fn set_num_threads(n: usize) -> Result<()> {
    if n > max_threads() {
        return Err(Error::new(
            MESHSEQ_ERR_INVALID_ARGUMENT,
            format!(
                "n = {n} threads: at most {MAX_THREADS_PER_CORE} per core are allowed \
                 ({} on this machine of {} cores); 0 means one per core",
                max_threads(),
                cores()
            ),
        ));
    }
    let pool = build(n)?;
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
