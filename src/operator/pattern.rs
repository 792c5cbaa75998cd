//! The sparsity pattern of the space-time operator (SPEC §4), shared by `W`,
//! `L` and `Delta_u`. It depends only on the connectivity, `K` and the
//! temporal band's radius, so it is computed once per operator and reused.
//!
//! Row `(k, i)` stores, in increasing column order: `(k-d, i)` for
//! `d = R..1` with `k-d >= 0`, then `(k, j)` for `j` in `{i} ∪ neighbours(i)`
//! sorted, then `(k+d, i)` for `d = 1..R` with `k+d < K`.

use std::sync::Arc;

use rayon::prelude::*;

use crate::connectivity::Connectivity;
use crate::error::{Error, ErrorKind, Result, checked_mul, try_vec};
use crate::sparse::SparsityPattern;
use crate::weighting::TemporalBand;

/// Row layout shared by every frame: for vertex `i`, the sorted spatial
/// columns `{i} ∪ neighbours(i)` with the edge index of each (`DIAGONAL` for `i`).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct RowTemplate {
    pub(super) offsets: Vec<usize>,
    pub(super) columns: Vec<u32>,
    pub(super) edges: Vec<u32>,
}

pub(super) const DIAGONAL: u32 = u32::MAX;

impl RowTemplate {
    pub(super) fn new(conn: &Connectivity) -> Self {
        let v = conn.n_vertices();
        let mut offsets = vec![0usize; v + 1];
        for &[i, j] in conn.edges() {
            offsets[i as usize + 1] += 1;
            offsets[j as usize + 1] += 1;
        }
        for i in 0..v {
            offsets[i + 1] += offsets[i] + 1;
        }
        // Edges are sorted by (i, j), i < j: appending in edge order gives each
        // vertex its smaller neighbours ascending, then its larger ones ascending.
        let mut lower: Vec<Vec<(u32, u32)>> = vec![Vec::new(); v];
        let mut upper: Vec<Vec<(u32, u32)>> = vec![Vec::new(); v];
        for (e, &[i, j]) in conn.edges().iter().enumerate() {
            upper[i as usize].push((j, e as u32));
            lower[j as usize].push((i, e as u32));
        }
        let n = offsets[v];
        let (mut columns, mut edges) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for i in 0..v {
            let row = lower[i]
                .iter()
                .copied()
                .chain([(i as u32, DIAGONAL)])
                .chain(upper[i].iter().copied());
            for (c, e) in row {
                columns.push(c);
                edges.push(e);
            }
        }
        RowTemplate {
            offsets,
            columns,
            edges,
        }
    }

    pub(super) fn row(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }

    /// The `V x V` pattern of one spatial block.
    pub(super) fn spatial_pattern(&self) -> Result<SparsityPattern> {
        SparsityPattern::new(
            self.offsets.len() - 1,
            self.offsets.clone(),
            self.columns.clone(),
        )
    }
}

/// The `VK x VK` space-time pattern for `conn`, `n_frames` frames and a
/// temporal band of requested radius `radius` (`>= 1`; 1 for the DEC and
/// uniform weightings, see [`Weighting::radius`](crate::Weighting::radius)): diagonal, spatial edges in
/// every frame and temporal edges `(k, i) - (k+d, i)` for `d = 1..R`,
/// `R = min(radius, K-1)`, explicit zeros kept, so
/// `nnz = VK + 2EK + 2V sum_{d=1..R} (K-d)` (`VK + 2EK + 2V(K-1)` for `R = 1`).
/// It depends only on the connectivity, `K` and `R`.
pub fn space_time_pattern(
    conn: &Connectivity,
    n_frames: usize,
    radius: usize,
) -> Result<Arc<SparsityPattern>> {
    let band = TemporalBand::new(n_frames, conn.n_vertices(), radius)?;
    space_time_pattern_from(&RowTemplate::new(conn), &band)
}

pub(super) fn space_time_pattern_from(
    t: &RowTemplate,
    band: &TemporalBand,
) -> Result<Arc<SparsityPattern>> {
    let v = t.offsets.len() - 1;
    let n_frames = band.n_frames();
    let n = checked_mul(v, n_frames, "V*K")?;
    if n > u32::MAX as usize {
        return Err(Error::new(
            ErrorKind::SizeOverflow,
            format!("V*K = {n} does not fit 32-bit column indices"),
        ));
    }
    // The pattern, the values and their scaled copies are the operator's
    // largest arrays (nnz ~ 9VK entries each): allocated fallibly, so a
    // sequence too long for the memory left is OUT_OF_MEMORY, not an abort.
    let indptr = row_pointers(t, band)?;
    let mut indices = try_vec(indptr[n], 0u32)?;
    for_each_frame_mut(&mut indices, &indptr, v, |k, out| {
        let (before, after) = (band.n_before(k), band.n_after(k));
        let mut p = 0;
        for i in 0..v {
            let mut push = |c: usize| {
                out[p] = c as u32;
                p += 1;
            };
            for d in (1..=before).rev() {
                push((k - d) * v + i);
            }
            for &j in &t.columns[t.row(i)] {
                push(k * v + j as usize);
            }
            for d in 1..=after {
                push((k + d) * v + i);
            }
        }
    });
    Ok(Arc::new(SparsityPattern::new(n, indptr, indices)?))
}

fn row_pointers(t: &RowTemplate, band: &TemporalBand) -> Result<Vec<usize>> {
    let v = t.offsets.len() - 1;
    let n_frames = band.n_frames();
    let mut indptr = Vec::new();
    indptr.try_reserve_exact(v * n_frames + 1)?;
    indptr.push(0);
    let mut total = 0usize;
    for k in 0..n_frames {
        let temporal = band.n_before(k) + band.n_after(k);
        for i in 0..v {
            total = total
                .checked_add(t.offsets[i + 1] - t.offsets[i] + temporal)
                .ok_or_else(|| Error::new(ErrorKind::SizeOverflow, "nnz overflows"))?;
            indptr.push(total);
        }
    }
    Ok(indptr)
}

/// Runs `fill(k, entries of frame k's rows)` for every frame in parallel.
pub(super) fn for_each_frame_mut<T: Send>(
    data: &mut [T],
    indptr: &[usize],
    v: usize,
    fill: impl Fn(usize, &mut [T]) + Sync,
) {
    frame_blocks(data, indptr, v)
        .into_par_iter()
        .enumerate()
        .for_each(|(k, block)| fill(k, block));
}

/// `data` (one entry per stored entry) split into the entries of each frame's rows.
pub(super) fn frame_blocks<'a, T>(
    mut data: &'a mut [T],
    indptr: &[usize],
    v: usize,
) -> Vec<&'a mut [T]> {
    let n_frames = (indptr.len() - 1) / v;
    let mut blocks = Vec::with_capacity(n_frames);
    for k in 0..n_frames {
        let len = indptr[(k + 1) * v] - indptr[k * v];
        let (block, tail) = data.split_at_mut(len);
        blocks.push(block);
        data = tail;
    }
    blocks
}
