//! The free-unknown system's structure: which unknowns are solved, their
//! graph (for the ordering), the permuted pattern handed to faer, and the
//! couplings to held unknowns (moved to the right-hand side).

use crate::sparse::CsrMatrix;

use super::ordering::Graph;

/// Marks "no entry": a held unknown in `free_of_global`, an added diagonal in `src`.
pub(crate) const NONE: usize = usize::MAX;

/// The map between global unknowns (`0..n_total`) and free ones (`0..n`).
pub(crate) struct FreeSet {
    /// `free[f]` = global index of free unknown `f`; `None` when all are free.
    pub free: Option<Vec<u32>>,
    /// `free_of_global[u]` = free index of `u`, or [`NONE`]; empty when all are free.
    pub free_of_global: Vec<usize>,
    pub n_total: usize,
}

impl FreeSet {
    /// `free` must be strictly increasing and below `n_total` (checked by the caller).
    pub fn new(n_total: usize, free: Option<&[u32]>) -> Self {
        match free {
            None => FreeSet {
                free: None,
                free_of_global: Vec::new(),
                n_total,
            },
            Some(f) => {
                let mut free_of_global = vec![NONE; n_total];
                for (k, &u) in f.iter().enumerate() {
                    free_of_global[u as usize] = k;
                }
                FreeSet {
                    free: Some(f.to_vec()),
                    free_of_global,
                    n_total,
                }
            }
        }
    }

    /// Number of free unknowns.
    pub fn n(&self) -> usize {
        self.free.as_ref().map_or(self.n_total, Vec::len)
    }

    /// Global index of free unknown `f`.
    pub fn global(&self, f: usize) -> usize {
        self.free.as_ref().map_or(f, |v| v[f] as usize)
    }

    /// Free index of global unknown `u`, `None` when it is held.
    pub fn free_index(&self, u: usize) -> Option<usize> {
        if self.free.is_none() {
            return Some(u);
        }
        let f = self.free_of_global[u];
        (f != NONE).then_some(f)
    }
}

/// The graph of the free-free block of `s` (off-diagonal entries only).
pub(crate) fn free_graph(s: &CsrMatrix, fs: &FreeSet) -> Graph {
    let p = s.pattern();
    let mut xadj = Vec::with_capacity(fs.n() + 1);
    let mut adj = Vec::with_capacity(s.nnz());
    xadj.push(0);
    for f in 0..fs.n() {
        let u = fs.global(f);
        adj.extend(
            p.row(u)
                .iter()
                .filter(|&&j| j as usize != u)
                .filter_map(|&j| fs.free_index(j as usize)),
        );
        xadj.push(adj.len());
    }
    Graph { xadj, adj }
}

/// The mesh graph of one frame: vertices `i`, `j` adjacent when some frame
/// couples unknowns `k*V+i` and `k*V+j` (the union over frames, so a pattern
/// that drops edges in some frames still gives a valid ordering).
pub(crate) fn spatial_graph(s: &CsrMatrix, n_vertices: usize) -> Graph {
    let v = n_vertices;
    let n_frames = s.n() / v;
    let p = s.pattern();
    let mut mark = vec![NONE; v];
    let mut xadj = Vec::with_capacity(v + 1);
    let mut adj = Vec::new();
    xadj.push(0);
    for i in 0..v {
        let start = adj.len();
        for k in 0..n_frames {
            for &j in p.row(k * v + i) {
                let j = j as usize;
                if j / v == k && j % v != i && mark[j % v] != i {
                    mark[j % v] = i;
                    adj.push(j % v);
                }
            }
        }
        adj[start..].sort_unstable();
        xadj.push(adj.len());
    }
    Graph { xadj, adj }
}

/// The free-free block of the system, permuted, as a full (both triangles)
/// column-major pattern with sorted rows and the diagonal always present.
pub(crate) struct PermutedPattern {
    pub col_ptr: Vec<usize>,
    pub row_idx: Vec<usize>,
    /// Storage position in `s` of each entry, [`NONE`] for an added diagonal.
    pub src: Vec<usize>,
    /// Position of each column's diagonal entry in `row_idx`.
    pub diag: Vec<usize>,
}

/// Builds the pattern of `P A[free, free] P^T` with `perm[new] = old free index`.
pub(crate) fn permuted_pattern(
    s: &CsrMatrix,
    fs: &FreeSet,
    perm: &[usize],
    perm_inv: &[usize],
) -> PermutedPattern {
    let p = s.pattern();
    let n = perm.len();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(s.nnz());
    let mut src = Vec::with_capacity(s.nnz());
    let mut diag = Vec::with_capacity(n);
    let mut entries: Vec<(usize, usize)> = Vec::new();
    col_ptr.push(0);
    for (c, &f) in perm.iter().enumerate() {
        let u = fs.global(f);
        let range = p.indptr()[u]..p.indptr()[u + 1];
        entries.clear();
        entries.extend(range.filter_map(|q| {
            fs.free_index(p.indices()[q] as usize)
                .map(|g| (perm_inv[g], q))
        }));
        if !entries.iter().any(|&(r, _)| r == c) {
            entries.push((c, NONE));
        }
        entries.sort_unstable();
        let base = row_idx.len();
        diag.push(base + entries.iter().position(|&(r, _)| r == c).expect("diagonal"));
        row_idx.extend(entries.iter().map(|&(r, _)| r));
        src.extend(entries.iter().map(|&(_, q)| q));
        col_ptr.push(row_idx.len());
    }
    PermutedPattern {
        col_ptr,
        row_idx,
        src,
        diag,
    }
}

/// The couplings of free rows to held unknowns, `A[free, held] = -S[free, held]`,
/// as CSR over free rows (in free order) with global column indices.
pub(crate) struct HeldCoupling {
    pub ptr: Vec<usize>,
    pub col: Vec<u32>,
    /// The values of `S` (not `A`): the correction adds `S x_held`.
    pub s_val: Vec<f64>,
}

pub(crate) fn held_coupling(s: &CsrMatrix, fs: &FreeSet) -> HeldCoupling {
    let p = s.pattern();
    let mut out = HeldCoupling {
        ptr: vec![0],
        col: Vec::new(),
        s_val: Vec::new(),
    };
    if fs.free.is_some() {
        for f in 0..fs.n() {
            let u = fs.global(f);
            for q in p.indptr()[u]..p.indptr()[u + 1] {
                let j = p.indices()[q];
                if fs.free_index(j as usize).is_none() {
                    out.col.push(j);
                    out.s_val.push(s.values()[q]);
                }
            }
            out.ptr.push(out.col.len());
        }
    }
    out
}

impl PermutedPattern {
    /// Keeps one triangle: rows `>= c` of column `c` (`lower`), else rows `<= c`.
    /// faer's supernodal numeric factorisation reads the lower triangle and
    /// skips the rest, but its simplicial one reads every stored entry as
    /// part of the upper triangle, so a full pattern would be wrong there.
    pub fn triangle(self, lower: bool) -> PermutedPattern {
        let n = self.diag.len();
        let mut out = PermutedPattern {
            col_ptr: Vec::with_capacity(n + 1),
            row_idx: Vec::with_capacity(self.row_idx.len() / 2 + n),
            src: Vec::with_capacity(self.row_idx.len() / 2 + n),
            diag: Vec::with_capacity(n),
        };
        out.col_ptr.push(0);
        for c in 0..n {
            for q in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.row_idx[q];
                if (lower && r >= c) || (!lower && r <= c) {
                    if r == c {
                        out.diag.push(out.row_idx.len());
                    }
                    out.row_idx.push(r);
                    out.src.push(self.src[q]);
                }
            }
            out.col_ptr.push(out.row_idx.len());
        }
        out
    }
}
