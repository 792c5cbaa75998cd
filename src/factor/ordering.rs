//! Fill-reducing orderings of the free-unknown graph: METIS nested dissection
//! (of the whole graph, or of one frame's mesh graph expanded over time) and
//! faer's AMD, followed by an elimination-tree postorder.
//!
//! Every ordering is returned as `perm` with `perm[new] = old` (METIS's `perm`
//! and faer's forward permutation use the same convention).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::SymbolicSparseColMatRef;
use faer::sparse::linalg::{amd, cholesky::simplicial, qr};

use crate::error::{Error, ErrorKind, Result};

/// An undirected graph in CSR adjacency form: the neighbours of vertex `v`
/// are `adj[xadj[v]..xadj[v+1]]` (no self loops, every edge stored both ways).
pub(crate) struct Graph {
    pub xadj: Vec<usize>,
    pub adj: Vec<usize>,
}

impl Graph {
    pub fn n(&self) -> usize {
        self.xadj.len() - 1
    }
}

fn oom(what: &str) -> Error {
    Error::new(ErrorKind::OutOfMemory, format!("{what}: allocation failed"))
}

/// METIS nested dissection (`METIS_NodeND`, default options: its random seed
/// is fixed, so the ordering is reproducible). Falls back to AMD when the
/// graph does not fit METIS's 32-bit indices.
pub(crate) fn metis(g: &Graph) -> Result<Vec<usize>> {
    let n = g.n();
    if g.adj.is_empty() {
        return Ok((0..n).collect());
    }
    let fits = |x: usize| i32::try_from(x).is_ok();
    if !fits(n) || !fits(g.adj.len()) {
        return amd_order(g);
    }
    let mut xadj: Vec<i32> = g.xadj.iter().map(|&x| x as i32).collect();
    let mut adj: Vec<i32> = g.adj.iter().map(|&x| x as i32).collect();
    let mut perm = vec![0i32; n];
    let mut iperm = vec![0i32; n];
    let status = node_nd(&mut xadj, &mut adj, &mut perm, &mut iperm);
    if status != metis_sys::rstatus_et_METIS_OK {
        let kind = if status == metis_sys::rstatus_et_METIS_ERROR_MEMORY {
            ErrorKind::OutOfMemory
        } else {
            ErrorKind::Internal
        };
        return Err(Error::new(
            kind,
            format!("METIS_NodeND failed with status {status}"),
        ));
    }
    Ok(perm.into_iter().map(|p| p as usize).collect())
}

/// Serialises calls into METIS: its random number generator (GKlib's
/// `random.c`) is process-global, unlocked state, reseeded at the start of
/// every call. Two concurrent calls race on it, and then give orderings that
/// depend on timing (seen as a flaky bitwise comparison in `tests/factor.rs`).
/// Any other METIS user in the process should take this lock too.
pub(crate) static METIS_LOCK: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// The one call into C: `METIS_NodeND` on a validated CSR graph.
fn node_nd(xadj: &mut [i32], adj: &mut [i32], perm: &mut [i32], iperm: &mut [i32]) -> i32 {
    let mut n = (xadj.len() - 1) as i32;
    // Nothing panics while the lock is held, but a poisoned lock is harmless.
    let _guard = METIS_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    assert!(perm.len() == n as usize && iperm.len() == n as usize);
    assert!(xadj[n as usize] as usize == adj.len());
    // SAFETY: `xadj` has n+1 entries ending at `adj.len()`, every `adj` entry
    // is a vertex in 0..n (built by `free_graph`/`spatial_graph`), `perm` and
    // `iperm` have n entries; METIS only reads the graph and writes the two
    // permutations; null `vwgt`/`options` select unit weights and defaults.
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

/// faer's approximate minimum degree ordering.
pub(crate) fn amd_order(g: &Graph) -> Result<Vec<usize>> {
    let n = g.n();
    let a = SymbolicSparseColMatRef::new_checked(n, n, &g.xadj, None, &g.adj);
    let mut perm = vec![0usize; n];
    let mut perm_inv = vec![0usize; n];
    let req = amd::order_scratch::<usize>(n, g.adj.len());
    let mut mem = MemBuffer::try_new(req).map_err(|_| oom("AMD workspace"))?;
    amd::order(
        &mut perm,
        &mut perm_inv,
        a,
        amd::Control::default(),
        MemStack::new(&mut mem),
    )
    .map_err(|e| Error::new(ErrorKind::OutOfMemory, format!("AMD ordering: {e:?}")))?;
    Ok(perm)
}

/// Nested dissection of one frame's mesh graph (`spatial`, `V` vertices),
/// each vertex's copies in all frames numbered consecutively (frame order).
/// `free_of_global[u]` is the free index of global unknown `u = k*V + i`
/// (`None` when held); the result orders the free unknowns.
pub(crate) fn metis_frame_graph(
    spatial: &Graph,
    n_frames: usize,
    free_of_global: impl Fn(usize) -> Option<usize>,
    n_free: usize,
) -> Result<Vec<usize>> {
    let v = spatial.n();
    let vertex_order = metis(spatial)?;
    let mut perm = Vec::with_capacity(n_free);
    for &i in &vertex_order {
        perm.extend((0..n_frames).filter_map(|k| free_of_global(k * v + i)));
    }
    debug_assert_eq!(perm.len(), n_free);
    Ok(perm)
}

/// Relabels `perm` so that the elimination tree of the permuted matrix is
/// postordered: same fill, but every subtree (and so every chain that can
/// form a supernode) gets consecutive columns. `upper` must give the
/// pattern of the matrix permuted by `perm` (column-major, both triangles or
/// the upper one). Also returns nnz(L) (the column counts' sum; a postorder
/// does not change it).
pub(crate) fn postorder(
    perm: &[usize],
    col_ptr: &[usize],
    row_idx: &[usize],
) -> Result<(Vec<usize>, usize)> {
    let n = perm.len();
    let a = SymbolicSparseColMatRef::new_checked(n, n, col_ptr, None, row_idx);
    let req = StackReq::any_of(&[
        simplicial::prefactorize_symbolic_cholesky_scratch::<usize>(n, row_idx.len()),
        qr::postorder_scratch::<usize>(n),
    ]);
    let mut mem = MemBuffer::try_new(req).map_err(|_| oom("postorder workspace"))?;
    let mut etree = vec![0isize; n];
    let mut col_counts = vec![0usize; n];
    let etree = simplicial::prefactorize_symbolic_cholesky(
        &mut etree,
        &mut col_counts,
        a,
        MemStack::new(&mut mem),
    );
    let mut post = vec![0usize; n];
    qr::postorder(&mut post, etree, MemStack::new(&mut mem));
    let fill = col_counts.iter().sum();
    Ok((post.iter().map(|&p| perm[p]).collect(), fill))
}

/// The inverse of a permutation.
pub(crate) fn inverse(perm: &[usize]) -> Vec<usize> {
    let mut inv = vec![0usize; perm.len()];
    for (new, &old) in perm.iter().enumerate() {
        inv[old] = new;
    }
    inv
}
