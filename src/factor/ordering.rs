//! Fill-reducing orderings of the free-unknown graph: METIS nested dissection
//! (of the whole graph, or of one frame's mesh graph expanded over time) and
//! faer's AMD, followed by an elimination-tree postorder.
//!
//! Every ordering is returned as `perm` with `perm[new] = old` (METIS's `perm`
//! and faer's forward permutation use the same convention).

use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::sparse::SymbolicSparseColMatRef;
use faer::sparse::linalg::{amd, cholesky::simplicial, qr};

use super::metis::node_nd;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A `w x h` grid graph (4-neighbour), big enough for METIS to take
    /// random decisions (multilevel coarsening, refinement).
    fn grid(w: usize, h: usize) -> Graph {
        let mut xadj = vec![0];
        let mut adj = Vec::new();
        for y in 0..h {
            for x in 0..w {
                if y > 0 {
                    adj.push((y - 1) * w + x);
                }
                if x > 0 {
                    adj.push(y * w + x - 1);
                }
                if x + 1 < w {
                    adj.push(y * w + x + 1);
                }
                if y + 1 < h {
                    adj.push((y + 1) * w + x);
                }
                xadj.push(adj.len());
            }
        }
        Graph { xadj, adj }
    }

    #[test]
    fn metis_orderings_from_many_threads_are_identical() {
        let g = grid(60, 45);
        let reference = metis(&g).unwrap();
        let mut sorted = reference.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..g.n()).collect::<Vec<_>>(), "not a permutation");
        let results: Vec<Vec<Vec<usize>>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..8)
                .map(|_| s.spawn(|| (0..6).map(|_| metis(&g).unwrap()).collect()))
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for (t, per_thread) in results.iter().enumerate() {
            for (r, perm) in per_thread.iter().enumerate() {
                assert!(perm == &reference, "thread {t}, run {r}: another ordering");
            }
        }
    }
}
