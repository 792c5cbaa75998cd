//! Triangular solves with a supernodal factor, on right-hand sides stored
//! row-major (`n x k`, the `k` values of one unknown adjacent).
//!
//! faer's own supernodal solve keeps the right-hand sides column-major and
//! scatters each supernode's update one column at a time; with ARAP's 4
//! columns the row-major layout touches each updated row once (one cache
//! line instead of four), and the dense kernels work on contiguous blocks.
//!
//! The solves are memory-bound sweeps over `L`, so they run in parallel over
//! independent subtrees of the supernodal elimination tree ([`SolvePlan`]):
//! each subtree works on a private copy of its rows and collects its updates
//! of the rows above it (its ancestors, the "top" of the tree) in a buffer of
//! its own; the buffers are added in subtree order and the top is solved
//! sequentially. The subtrees are chosen from the tree alone, so the result
//! is the same for any number of threads.

use std::collections::BinaryHeap;

use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::sparse::linalg::cholesky::supernodal::{SupernodalLltRef, SymbolicSupernodalCholesky};
use faer::{Accum, MatMut, MatRef, Par};
use rayon::prelude::*;

/// The tree is split until no subtree holds more than this fraction of the
/// factor's entries (or the top would hold more than [`MAX_TOP_SHARE`]).
const SUBTREE_SHARE: f64 = 1.0 / 16.0;

/// Splitting stops before the sequential top holds more than this fraction.
const MAX_TOP_SHARE: f64 = 0.25;

/// Where each row of the factor lives during a solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Home {
    /// Row `local` of subtree `subtree`'s private copy.
    Subtree { subtree: u32, local: u32 },
    /// Slot `slot` of the top rows.
    Top { slot: u32 },
}

/// Independent subtrees of the supernodal elimination tree and the top part
/// above them (every supernode is in exactly one of them).
#[derive(Debug, Clone)]
pub(crate) struct SolvePlan {
    /// Supernodes of each subtree, increasing (children before parents).
    subtrees: Vec<Vec<usize>>,
    /// Rows of each subtree, in the order of its private copy.
    subtree_rows: Vec<Vec<usize>>,
    /// Supernodes of the top, increasing.
    top: Vec<usize>,
    /// Rows of the top supernodes, increasing (`Home::Top` slots).
    top_rows: Vec<usize>,
    /// `home[row]`.
    home: Vec<Home>,
}

impl SolvePlan {
    /// The plan of `symbolic`: split from the roots down, largest subtree
    /// first, while a subtree is larger than [`SUBTREE_SHARE`] of the factor.
    pub fn new(symbolic: &SymbolicSupernodalCholesky<usize>) -> SolvePlan {
        let ns = symbolic.n_supernodes();
        let begin = symbolic.supernode_begin();
        let end = symbolic.supernode_end();
        let mut owner_of_row = vec![0usize; symbolic.nrows()];
        for s in 0..ns {
            owner_of_row[begin[s]..end[s]]
                .iter_mut()
                .for_each(|o| *o = s);
        }
        // Parent: the supernode of the first off-diagonal row (rows of a
        // pattern are increasing, parents come after their children).
        let mut children = vec![Vec::new(); ns];
        let mut roots = Vec::new();
        let mut work = vec![0.0f64; ns];
        for s in 0..ns {
            let node = symbolic.supernode(s);
            let w = (end[s] - begin[s]) as f64;
            work[s] += w * (w + node.pattern().len() as f64);
            match node.pattern().first() {
                Some(&row) => children[owner_of_row[row]].push(s),
                None => roots.push(s),
            }
        }
        let mut subtree_work = work.clone();
        for s in 0..ns {
            if let Some(&row) = symbolic.supernode(s).pattern().first() {
                subtree_work[owner_of_row[row]] += subtree_work[s];
            }
        }
        let total: f64 = work.iter().sum();
        // The cut, largest subtree first (work >= 0, so its bits order like its
        // value; ties go to the higher index): O(log n) per split.
        let key = |s: usize| (subtree_work[s].to_bits(), s);
        let mut cut: BinaryHeap<(u64, usize)> = roots.into_iter().map(key).collect();
        let (mut top, mut top_work) = (Vec::new(), 0.0);
        while let Some(&(_, largest)) = cut.peek() {
            if subtree_work[largest] <= SUBTREE_SHARE * total
                || children[largest].is_empty()
                || top_work + work[largest] > MAX_TOP_SHARE * total
            {
                break;
            }
            cut.pop();
            top.push(largest);
            top_work += work[largest];
            cut.extend(children[largest].iter().map(|&c| key(c)));
        }
        let mut cut: Vec<usize> = cut.into_iter().map(|(_, s)| s).collect();
        cut.sort_unstable();
        top.sort_unstable();
        let subtrees: Vec<Vec<usize>> = cut
            .iter()
            .map(|&root| {
                let mut nodes = vec![root];
                let mut i = 0;
                while i < nodes.len() {
                    nodes.extend_from_slice(&children[nodes[i]]);
                    i += 1;
                }
                nodes.sort_unstable();
                nodes
            })
            .collect();
        let mut home = vec![Home::Top { slot: 0 }; symbolic.nrows()];
        let mut subtree_rows = Vec::with_capacity(subtrees.len());
        for (t, nodes) in subtrees.iter().enumerate() {
            let rows: Vec<usize> = nodes.iter().flat_map(|&s| begin[s]..end[s]).collect();
            for (local, &row) in rows.iter().enumerate() {
                home[row] = Home::Subtree {
                    subtree: t as u32,
                    local: local as u32,
                };
            }
            subtree_rows.push(rows);
        }
        let top_rows: Vec<usize> = top.iter().flat_map(|&s| begin[s]..end[s]).collect();
        for (slot, &row) in top_rows.iter().enumerate() {
            home[row] = Home::Top { slot: slot as u32 };
        }
        SolvePlan {
            subtrees,
            subtree_rows,
            top,
            top_rows,
            home,
        }
    }
}

/// Solves `L L^T X = B` in place; `x` is row-major `n x k`.
pub(crate) fn supernodal_solve(
    symbolic: &SymbolicSupernodalCholesky<usize>,
    plan: &SolvePlan,
    l_values: &[f64],
    x: &mut [f64],
    k: usize,
    par: Par,
) {
    let factor = SupernodalLltRef::new(symbolic, l_values);
    forward_subtrees(&factor, plan, x, k, par);
    let mut tmp = Vec::new();
    for &s in &plan.top {
        let node = factor.supernode(s);
        let (start, w) = (node.start(), node.val().ncols());
        let (head, tail) = x.split_at_mut((start + w) * k);
        forward(
            node.val(),
            &mut head[start * k..],
            node.pattern(),
            k,
            &mut tmp,
            par,
            |r, d| {
                let i = node.pattern()[r];
                subtract(&mut tail[(i - start - w) * k..][..k], d);
            },
        );
    }
    for &s in plan.top.iter().rev() {
        let node = factor.supernode(s);
        let (start, w) = (node.start(), node.val().ncols());
        let (head, tail) = x.split_at_mut((start + w) * k);
        let tail: &[f64] = tail;
        backward(
            node.val(),
            &mut head[start * k..],
            node.pattern(),
            k,
            &mut tmp,
            par,
            |r| &tail[(node.pattern()[r] - start - w) * k..][..k],
        );
    }
    backward_subtrees(&factor, plan, x, k, par);
}

/// The forward sweep of every subtree (in parallel), then their updates of
/// the top rows added to `x` in subtree order.
fn forward_subtrees(
    factor: &SupernodalLltRef<'_, usize, f64>,
    plan: &SolvePlan,
    x: &mut [f64],
    k: usize,
    par: Par,
) {
    let n_top = plan.top_rows.len();
    let results: Vec<(Vec<f64>, Vec<f64>)> = map_subtrees(plan, |t| {
        let mut local = gather(x, &plan.subtree_rows[t], k);
        let mut top = vec![0.0; n_top * k];
        let mut tmp = Vec::new();
        let mut first = 0;
        for &s in &plan.subtrees[t] {
            let node = factor.supernode(s);
            let w = node.val().ncols();
            let (head, tail) = local.split_at_mut((first + w) * k);
            let pattern = node.pattern();
            forward(
                node.val(),
                &mut head[first * k..],
                pattern,
                k,
                &mut tmp,
                par,
                |r, d| match plan.home[pattern[r]] {
                    Home::Subtree { local, .. } => {
                        let at = local as usize - first - w;
                        subtract(&mut tail[at * k..][..k], d);
                    }
                    Home::Top { slot } => subtract(&mut top[slot as usize * k..][..k], d),
                },
            );
            first += w;
        }
        (local, top)
    });
    for (t, (local, top)) in results.iter().enumerate() {
        scatter(x, &plan.subtree_rows[t], local, k);
        for (slot, &row) in plan.top_rows.iter().enumerate() {
            let (xr, tr) = (&mut x[row * k..][..k], &top[slot * k..][..k]);
            xr.iter_mut().zip(tr).for_each(|(v, &d)| *v += d);
        }
    }
}

/// The backward sweep of every subtree (in parallel; the top rows they read
/// are final).
fn backward_subtrees(
    factor: &SupernodalLltRef<'_, usize, f64>,
    plan: &SolvePlan,
    x: &mut [f64],
    k: usize,
    par: Par,
) {
    let shared: &[f64] = x;
    let results: Vec<Vec<f64>> = map_subtrees(plan, |t| {
        let mut local = gather(shared, &plan.subtree_rows[t], k);
        let mut tmp = Vec::new();
        let mut first = local.len() / k;
        for &s in plan.subtrees[t].iter().rev() {
            let node = factor.supernode(s);
            let w = node.val().ncols();
            first -= w;
            let (head, tail) = local.split_at_mut((first + w) * k);
            let tail: &[f64] = tail;
            let pattern = node.pattern();
            backward(
                node.val(),
                &mut head[first * k..],
                pattern,
                k,
                &mut tmp,
                par,
                |r| {
                    let row = pattern[r];
                    match plan.home[row] {
                        Home::Subtree { local, .. } => {
                            &tail[(local as usize - first - w) * k..][..k]
                        }
                        Home::Top { .. } => &shared[row * k..][..k],
                    }
                },
            );
        }
        local
    });
    for (t, local) in results.iter().enumerate() {
        scatter(x, &plan.subtree_rows[t], local, k);
    }
}

/// `f(t)` for every subtree `t`, in parallel (`Par` only chooses how faer's
/// dense kernels run; the subtrees' arithmetic is the same on any thread).
fn map_subtrees<T: Send>(plan: &SolvePlan, f: impl Fn(usize) -> T + Sync) -> Vec<T> {
    (0..plan.subtrees.len()).into_par_iter().map(&f).collect()
}

fn gather(x: &[f64], rows: &[usize], k: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(rows.len() * k);
    for &r in rows {
        out.extend_from_slice(&x[r * k..][..k]);
    }
    out
}

fn scatter(x: &mut [f64], rows: &[usize], local: &[f64], k: usize) {
    for (&r, values) in rows.iter().zip(local.chunks_exact(k)) {
        x[r * k..][..k].copy_from_slice(values);
    }
}

#[inline]
fn subtract(row: &mut [f64], d: &[f64]) {
    row.iter_mut().zip(d).for_each(|(v, &t)| *v -= t);
}

/// One supernode of the forward sweep: `x_top <- L_top^-1 x_top`, then
/// `update(r, d)` asks to subtract `d = (L_bot x_top)[r]` (`k` values) from
/// the row `pattern[r]`.
fn forward(
    val: MatRef<'_, f64>,
    x_top: &mut [f64],
    pattern: &[usize],
    k: usize,
    tmp: &mut Vec<f64>,
    par: Par,
    mut update: impl FnMut(usize, &[f64]),
) {
    let w = val.ncols();
    let (top, bot) = val.split_at_row(w);
    let x_top = &mut x_top[..w * k];
    if w == 1 {
        // Thin supernodes are common at the leaves: no dense-kernel overhead.
        let inv = 1.0 / top[(0, 0)];
        x_top.iter_mut().for_each(|v| *v *= inv);
        tmp.clear();
        tmp.resize(k, 0.0);
        for r in 0..pattern.len() {
            let lij = bot[(r, 0)];
            tmp.iter_mut()
                .zip(x_top.iter())
                .for_each(|(d, &t)| *d = lij * t);
            update(r, tmp);
        }
        return;
    }
    solve_lower_triangular_in_place(top, MatMut::from_row_major_slice_mut(x_top, w, k), par);
    if pattern.is_empty() {
        return;
    }
    tmp.clear();
    tmp.resize(pattern.len() * k, 0.0);
    matmul(
        MatMut::from_row_major_slice_mut(tmp, pattern.len(), k),
        Accum::Replace,
        bot,
        MatRef::from_row_major_slice(x_top, w, k),
        1.0,
        par,
    );
    for r in 0..pattern.len() {
        update(r, &tmp[r * k..][..k]);
    }
}

/// One supernode of the backward sweep: `x_top -= L_bot^T x[pattern]`, then
/// `x_top <- L_top^-T x_top`; `row(r)` gives the `k` values of `pattern[r]`.
fn backward<'a>(
    val: MatRef<'_, f64>,
    x_top: &mut [f64],
    pattern: &[usize],
    k: usize,
    tmp: &mut Vec<f64>,
    par: Par,
    row: impl Fn(usize) -> &'a [f64],
) {
    let w = val.ncols();
    let (top, bot) = val.split_at_row(w);
    let x_top = &mut x_top[..w * k];
    if w == 1 {
        for r in 0..pattern.len() {
            let lij = bot[(r, 0)];
            x_top
                .iter_mut()
                .zip(row(r))
                .for_each(|(v, &t)| *v -= lij * t);
        }
        let inv = 1.0 / top[(0, 0)];
        x_top.iter_mut().for_each(|v| *v *= inv);
        return;
    }
    if !pattern.is_empty() {
        tmp.clear();
        tmp.reserve(pattern.len() * k);
        for r in 0..pattern.len() {
            tmp.extend_from_slice(row(r));
        }
        matmul(
            MatMut::from_row_major_slice_mut(x_top, w, k),
            Accum::Add,
            bot.transpose(),
            MatRef::from_row_major_slice(tmp, pattern.len(), k),
            -1.0,
            par,
        );
    }
    solve_upper_triangular_in_place(
        top.transpose(),
        MatMut::from_row_major_slice_mut(x_top, w, k),
        par,
    );
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use crate::factor::{Diagonal, Factor, FactorOptions, SystemSpec};
    use crate::operator::{Laplacian, LaplacianOptions};
    use crate::synthetic::BarShape;

    #[test]
    fn the_plan_splits_the_tree_into_disjoint_parts() {
        let seq = BarShape::default().bending_sequence(12, 1.5).unwrap();
        let lap = Laplacian::new(Arc::new(seq), &LaplacianOptions::default()).unwrap();
        let mass = lap.mass().to_vec();
        let spec = SystemSpec {
            stiffness: lap.stiffness(),
            mass: &mass,
            alpha: 1.0,
            diagonal: Diagonal::None,
            free: None,
            n_vertices: Some(lap.sequence().n_vertices()),
        };
        let f = Factor::new(&spec, &FactorOptions::default()).unwrap();
        let plan = f.analysis.solve_plan.as_ref().expect("a supernodal factor");
        // Every supernode in exactly one part, every row in exactly one place.
        let mut seen: Vec<usize> = plan.subtrees.iter().flatten().copied().collect();
        seen.extend(&plan.top);
        seen.sort_unstable();
        let n_supernodes = seen.len();
        assert!(seen.iter().copied().eq(0..n_supernodes));
        let mut rows: Vec<usize> = plan.subtree_rows.iter().flatten().copied().collect();
        rows.extend(&plan.top_rows);
        rows.sort_unstable();
        assert!(rows.iter().copied().eq(0..plan.home.len()));
        // The tree was split, so the parallel path runs.
        assert!(plan.subtrees.len() >= 2, "{} subtrees", plan.subtrees.len());
    }
}
