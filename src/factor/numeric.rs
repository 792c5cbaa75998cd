//! Numeric supernodal LLᵀ over faer's symbolic structure, with independent
//! parts of the supernodal elimination tree factorised in parallel.
//!
//! Each supernode `s` (columns `begin..end`, `w` of them, and `p` rows below
//! its diagonal block) is factorised left-looking: its `(w + p) x w` panel is
//! assembled from `A`, every descendant `d` whose rows meet `begin..end`
//! subtracts `L_d[rows >= begin] L_d[begin..end]^T` (the descendants in
//! increasing order, always the same), then the `w x w` diagonal block gets a
//! dense Cholesky factorisation and the rows below it a triangular solve.
//! The dense work goes to faer's kernels (matmul, llt, triangular solve).
//!
//! A supernode reads only its descendants, so the schedule ([`NumericPlan`])
//! is free as long as descendants come first. The tree is cut, from the roots
//! down, into subtrees of at most [`SUBTREE_SHARE`] of the work, factorised in
//! parallel, each sequentially; the supernodes above them (the "top") are
//! grouped by level (height above the subtrees), the supernodes of a level
//! factorised in parallel, the levels in turn. The plan depends on the tree
//! alone and every supernode's arithmetic is the same on any thread, so the
//! factor is bit-identical for any number of threads.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{
    LltError, LltRegularization, cholesky_in_place, cholesky_in_place_scratch,
};
use faer::linalg::matmul::matmul;
use faer::linalg::matmul::triangular::{self, BlockStructure};
use faer::linalg::triangular_solve::solve_lower_triangular_in_place;
use faer::sparse::SparseColMatRef;
use faer::sparse::linalg::cholesky::supernodal::SymbolicSupernodalCholesky;
use faer::{Accum, MatMut, MatRef, Par};
use rayon::prelude::*;

/// The tree is cut until no subtree holds more than this fraction of the
/// factorisation's work.
const SUBTREE_SHARE: f64 = 1.0 / 32.0;

/// Supernodes of the top whose work (multiply-adds, see [`NumericPlan`])
/// exceeds this run faer's dense kernels with the caller's `Par`; smaller
/// ones sequentially (the kernels' own parallelism does not pay off there).
const PAR_KERNEL_MIN_WORK: f64 = 4.0e6;

/// Descendant updates with fewer multiply-adds than this are computed by a
/// plain loop, without a dense kernel call.
const SMALL_UPDATE: usize = 256;

/// The schedule of one supernodal structure.
#[derive(Debug, Clone)]
pub(crate) struct NumericPlan {
    /// `updaters[update_ptr[s]..update_ptr[s + 1]]`: the descendants whose
    /// rows meet the columns of `s`, increasing.
    update_ptr: Vec<usize>,
    updaters: Vec<usize>,
    /// Supernodes of each independent subtree, increasing.
    subtrees: Vec<Vec<usize>>,
    /// Position of a subtree supernode in its subtree's list.
    local: Vec<usize>,
    /// The top supernodes by level: no supernode of a level is an ancestor
    /// of another; every descendant is in a subtree or an earlier level.
    levels: Vec<Vec<usize>>,
    /// Work of each supernode: `w (w + p)^2` multiply-adds, roughly its
    /// dense factorisation plus the updates it sends to its ancestors.
    work: Vec<f64>,
}

impl NumericPlan {
    /// The plan of `symbolic`.
    pub fn new(symbolic: &SymbolicSupernodalCholesky<usize>) -> NumericPlan {
        let ns = symbolic.n_supernodes();
        let (begin, end) = (symbolic.supernode_begin(), symbolic.supernode_end());
        let mut owner = vec![0usize; symbolic.nrows()];
        for s in 0..ns {
            owner[begin[s]..end[s]].iter_mut().for_each(|o| *o = s);
        }
        // (ancestor, descendant) pairs, in increasing descendant order, then
        // bucketed by ancestor (a stable counting sort keeps that order).
        let mut count = vec![0usize; ns + 1];
        let mut pairs = Vec::new();
        for d in 0..ns {
            let mut last = usize::MAX;
            for &row in symbolic.supernode(d).pattern() {
                let s = owner[row];
                if s != last {
                    pairs.push((s, d));
                    count[s + 1] += 1;
                    last = s;
                }
            }
        }
        for s in 0..ns {
            count[s + 1] += count[s];
        }
        let update_ptr = count.clone();
        let mut updaters = vec![0usize; pairs.len()];
        for (s, d) in pairs {
            updaters[count[s]] = d;
            count[s] += 1;
        }

        let mut children = vec![Vec::new(); ns];
        let mut parent = vec![usize::MAX; ns];
        let mut roots = Vec::new();
        let mut work = vec![0.0f64; ns];
        for s in 0..ns {
            let pattern = symbolic.supernode(s).pattern();
            let w = (end[s] - begin[s]) as f64;
            work[s] = w * (w + pattern.len() as f64).powi(2);
            match pattern.first() {
                Some(&row) => {
                    parent[s] = owner[row];
                    children[owner[row]].push(s);
                }
                None => roots.push(s),
            }
        }
        let mut subtree_work = work.clone();
        for s in 0..ns {
            if parent[s] != usize::MAX {
                subtree_work[parent[s]] += subtree_work[s];
            }
        }
        let total: f64 = work.iter().sum();
        // Cut from the roots down, always the largest subtree of the cut
        // (ties to the higher index), until all are small enough.
        let key = |s: usize| (subtree_work[s].to_bits(), s);
        let mut cut: std::collections::BinaryHeap<(u64, usize)> =
            roots.into_iter().map(key).collect();
        let mut is_top = vec![false; ns];
        while let Some(&(_, largest)) = cut.peek() {
            if subtree_work[largest] <= SUBTREE_SHARE * total || children[largest].is_empty() {
                break;
            }
            cut.pop();
            is_top[largest] = true;
            cut.extend(children[largest].iter().map(|&c| key(c)));
        }
        let mut cut: Vec<usize> = cut.into_iter().map(|(_, s)| s).collect();
        cut.sort_unstable();
        let mut local = vec![0usize; ns];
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
                for (i, &s) in nodes.iter().enumerate() {
                    local[s] = i;
                }
                nodes
            })
            .collect();
        // Level of a top supernode: one more than its top children's.
        let mut level = vec![0usize; ns];
        let mut levels: Vec<Vec<usize>> = Vec::new();
        for s in (0..ns).filter(|&s| is_top[s]) {
            if levels.len() <= level[s] {
                levels.resize(level[s] + 1, Vec::new());
            }
            levels[level[s]].push(s);
            if parent[s] != usize::MAX {
                level[parent[s]] = level[parent[s]].max(level[s] + 1);
            }
        }
        NumericPlan {
            update_ptr,
            updaters,
            subtrees,
            local,
            levels,
            work,
        }
    }

    fn updaters(&self, s: usize) -> &[usize] {
        &self.updaters[self.update_ptr[s]..self.update_ptr[s + 1]]
    }

    /// Number of independent subtrees and of top levels.
    #[cfg(test)]
    pub fn shape(&self) -> (usize, usize) {
        (self.subtrees.len(), self.levels.len())
    }
}

/// Per-thread workspace.
struct Scratch {
    /// Row of the current supernode's panel holding global row `r` (only
    /// meaningful for the rows of its pattern).
    local_row: Vec<usize>,
    /// One descendant's update.
    update: Vec<f64>,
}

impl Scratch {
    fn new(n: usize) -> Scratch {
        Scratch {
            local_row: vec![0; n],
            update: Vec::new(),
        }
    }
}

/// Factorises `A = L L^T` into `l_values` (faer's supernodal layout, length
/// `symbolic.len_val()`); `a_lower` is the lower triangle of `A`, already
/// permuted. `par` is used for the dense kernels of the largest supernodes.
///
/// `progress(done)` is called on the calling thread after the independent
/// subtrees and after every level of the top (`done` supernodes factorised,
/// of `symbolic.n_supernodes()`); returning `false` stops the factorisation.
/// The reports fall between parallel phases, so they change no bit of `L`.
///
/// Errors: [`Failure::Pivot`]`(c)` when the pivot of column `c` is not
/// positive (or NaN): the first such column in elimination order, as a
/// sequential factorisation would find it; [`Failure::Stopped`] when
/// `progress` asked to stop (`l_values` is then partly written).
pub(crate) fn factorize(
    symbolic: &SymbolicSupernodalCholesky<usize>,
    plan: &NumericPlan,
    a_lower: SparseColMatRef<'_, usize, f64>,
    l_values: &mut [f64],
    par: Par,
    progress: &mut dyn FnMut(usize) -> bool,
) -> Result<(), Failure> {
    let ns = symbolic.n_supernodes();
    let n = symbolic.nrows();
    let ptr = symbolic.col_ptr_for_val();
    let mut slots: Vec<Option<&mut [f64]>> = Vec::with_capacity(ns);
    let mut rest = l_values;
    for s in 0..ns {
        let (head, tail) = rest.split_at_mut(ptr[s + 1] - ptr[s]);
        slots.push(Some(head));
        rest = tail;
    }

    let mut parts: Vec<Vec<&mut [f64]>> = plan
        .subtrees
        .iter()
        .map(|nodes| take(&mut slots, nodes))
        .collect();
    let failed = parts
        .par_iter_mut()
        .enumerate()
        .map_init(
            || Scratch::new(n),
            |scratch, (t, panels)| {
                for (i, &s) in plan.subtrees[t].iter().enumerate() {
                    let (done, rest) = panels.split_at_mut(i);
                    let done: &[&mut [f64]] = done;
                    let local = &plan.local;
                    let descendant = move |d: usize| -> &[f64] { &*done[local[d]] };
                    let ctx = Context {
                        symbolic,
                        plan,
                        a_lower,
                    };
                    ctx.supernode(s, rest[0], descendant, Par::Seq, scratch)?;
                }
                Ok(())
            },
        )
        .filter_map(Result::err)
        .min();
    if let Some(c) = failed {
        return Err(Failure::Pivot(c));
    }
    let mut done = 0;
    for (nodes, panels) in plan.subtrees.iter().zip(parts) {
        done += nodes.len();
        for (&s, panel) in nodes.iter().zip(panels) {
            slots[s] = Some(panel);
        }
    }
    if !progress(done) {
        return Err(Failure::Stopped(done));
    }

    for level in &plan.levels {
        let mut panels = take(&mut slots, level);
        let shared: &[Option<&mut [f64]>] = &slots;
        let descendant =
            move |d: usize| -> &[f64] { shared[d].as_deref().expect("a factorised descendant") };
        let failed = panels
            .par_iter_mut()
            .zip(level.par_iter())
            .map_init(
                || Scratch::new(n),
                |scratch, (panel, &s)| {
                    let kernel_par = if plan.work[s] > PAR_KERNEL_MIN_WORK {
                        par
                    } else {
                        Par::Seq
                    };
                    let ctx = Context {
                        symbolic,
                        plan,
                        a_lower,
                    };
                    ctx.supernode(s, panel, descendant, kernel_par, scratch)
                },
            )
            .filter_map(Result::err)
            .min();
        if let Some(c) = failed {
            return Err(Failure::Pivot(c));
        }
        for (&s, panel) in level.iter().zip(panels) {
            slots[s] = Some(panel);
        }
        done += level.len();
        if !progress(done) {
            return Err(Failure::Stopped(done));
        }
    }
    Ok(())
}

/// Why [`factorize`] ended without a factor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Failure {
    /// The pivot of this column is not positive.
    Pivot(usize),
    /// The progress callback asked to stop after this many supernodes.
    Stopped(usize),
}

/// Moves the panels of `nodes` out of `slots`.
fn take<'a>(slots: &mut [Option<&'a mut [f64]>], nodes: &[usize]) -> Vec<&'a mut [f64]> {
    nodes
        .iter()
        .map(|&s| slots[s].take().expect("each supernode is factorised once"))
        .collect()
}

#[derive(Clone, Copy)]
struct Context<'a> {
    symbolic: &'a SymbolicSupernodalCholesky<usize>,
    plan: &'a NumericPlan,
    a_lower: SparseColMatRef<'a, usize, f64>,
}

impl Context<'_> {
    /// Factorises supernode `s` into `panel` (column-major `(w + p) x w`),
    /// reading the finished panels of its descendants through `descendant`.
    fn supernode<'d>(
        &self,
        s: usize,
        panel: &mut [f64],
        descendant: impl Fn(usize) -> &'d [f64],
        par: Par,
        scratch: &mut Scratch,
    ) -> Result<(), usize> {
        let sym = self.symbolic;
        let (s0, s1) = (sym.supernode_begin()[s], sym.supernode_end()[s]);
        let w = s1 - s0;
        let pattern = sym.supernode(s).pattern();
        let m = w + pattern.len();
        let local_row = &mut scratch.local_row;
        for (i, &row) in pattern.iter().enumerate() {
            local_row[row] = w + i;
        }
        let at = |row: usize, local_row: &[usize]| {
            if row < s1 { row - s0 } else { local_row[row] }
        };

        panel.fill(0.0);
        for j in s0..s1 {
            let col = &mut panel[(j - s0) * m..][..m];
            let a = self.a_lower;
            for (i, &v) in a.row_idx_of_col(j).zip(a.val_of_col(j)) {
                if i >= j {
                    col[at(i, local_row)] += v;
                }
            }
        }

        for &d in self.plan.updaters(s) {
            let (d0, d1) = (sym.supernode_begin()[d], sym.supernode_end()[d]);
            let wd = d1 - d0;
            let d_pattern = sym.supernode(d).pattern();
            let md = wd + d_pattern.len();
            let first = d_pattern.partition_point(|&r| r < s0);
            let rows = &d_pattern[first..];
            let mid = rows.partition_point(|&r| r < s1);
            let mr = rows.len();
            let ld = descendant(d);
            // The update is U = L_d[rows] L_d[rows[..mid]]^T, `mr x mid`,
            // lower triangle only in its first `mid` rows.
            if wd * mr * mid <= SMALL_UPDATE {
                for c in 0..mid {
                    let col = &mut panel[(rows[c] - s0) * m..][..m];
                    for r in c..mr {
                        let mut u = 0.0;
                        for k in 0..wd {
                            let lk = &ld[k * md + wd + first..];
                            u += lk[r] * lk[c];
                        }
                        col[at(rows[r], local_row)] -= u;
                    }
                }
                continue;
            }
            let l = MatRef::from_column_major_slice(ld, md, wd).subrows(wd + first, mr);
            let l_mid = l.subrows(0, mid);
            let update = &mut scratch.update;
            update.clear();
            update.resize(mr * mid, 0.0);
            let u = MatMut::from_column_major_slice_mut(update, mr, mid);
            let (u_mid, u_below) = u.split_at_row_mut(mid);
            triangular::matmul(
                u_mid,
                BlockStructure::TriangularLower,
                Accum::Replace,
                l_mid,
                BlockStructure::Rectangular,
                l_mid.transpose(),
                BlockStructure::Rectangular,
                1.0,
                par,
            );
            matmul(
                u_below,
                Accum::Replace,
                l.subrows(mid, mr - mid),
                l_mid.transpose(),
                1.0,
                par,
            );
            for c in 0..mid {
                let col = &mut panel[(rows[c] - s0) * m..][..m];
                let uc = &update[c * mr..][..mr];
                for r in c..mr {
                    col[at(rows[r], local_row)] -= uc[r];
                }
            }
        }

        let panel = MatMut::from_column_major_slice_mut(panel, m, w);
        let (mut top, bottom) = panel.split_at_row_mut(w);
        if w == 1 {
            let pivot = top[(0, 0)];
            // NaN is not positive either.
            if pivot.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return Err(s0);
            }
            let l = pivot.sqrt();
            top[(0, 0)] = l;
            let inv = 1.0 / l;
            for v in bottom.col_mut(0).iter_mut() {
                *v *= inv;
            }
            return Ok(());
        }
        let mut mem = MemBuffer::new(cholesky_in_place_scratch::<f64>(w, par, Default::default()));
        let result = cholesky_in_place(
            top.as_mut(),
            LltRegularization::default(),
            par,
            MemStack::new(&mut mem),
            Default::default(),
        );
        if let Err(LltError::NonPositivePivot { index }) = result {
            return Err(s0 + index);
        }
        solve_lower_triangular_in_place(top.as_ref(), bottom.transpose_mut(), par);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use faer::sparse::linalg::cholesky::SymbolicCholeskyRaw;

    use crate::factor::{Diagonal, Factor, FactorOptions, SystemSpec};
    use crate::operator::{Laplacian, LaplacianOptions};
    use crate::sequence::MeshSequence;

    fn operator(seq: Arc<MeshSequence>) -> Laplacian {
        Laplacian::new(seq, &LaplacianOptions::default()).unwrap()
    }

    /// `L` of `M - W + diag(d)` (d on a few unknowns) with the given options,
    /// on a rayon pool of `threads` threads.
    fn l_values(lap: &Laplacian, parallel: bool, threads: usize) -> (Factor, Vec<f64>) {
        let mass = lap.mass().to_vec();
        let n = mass.len();
        let idx: Vec<u32> = (0..n as u32).step_by(97).collect();
        let w: Vec<f64> = idx.iter().map(|&i| 1.0 + (i % 5) as f64).collect();
        let spec = SystemSpec {
            stiffness: lap.stiffness(),
            mass: &mass,
            alpha: 0.5,
            diagonal: Diagonal::Sparse {
                indices: &idx,
                weights: &w,
            },
            free: None,
            n_vertices: Some(lap.sequence().n_vertices()),
        };
        let opts = FactorOptions {
            parallel,
            ..FactorOptions::default()
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let f = pool.install(|| Factor::new(&spec, &opts).unwrap());
        let l = f.l_values.clone();
        (f, l)
    }

    fn real_or_bar(name: &str, k: usize) -> Arc<MeshSequence> {
        crate::test_data::load_frames(name, k).unwrap_or_else(|| {
            Arc::new(
                crate::synthetic::BarShape::default()
                    .bending_sequence(24, 1.5)
                    .unwrap(),
            )
        })
    }

    #[test]
    fn the_plan_has_parallel_subtrees_and_levels_above_them() {
        let lap = operator(real_or_bar("elastic-cow", 6));
        let (f, _) = l_values(&lap, true, 1);
        let plan = f.analysis.numeric_plan.as_ref().expect("a parallel plan");
        let SymbolicCholeskyRaw::Supernodal(sn) = f.analysis.chol.raw() else {
            panic!("a supernodal factor");
        };
        let (subtrees, levels) = plan.shape();
        assert!(subtrees >= 8, "{subtrees} subtrees");
        assert!(levels >= 2, "{levels} levels");
        // Every supernode in exactly one part; every descendant of a level's
        // supernode in a subtree or an earlier level.
        let ns = sn.n_supernodes();
        let mut stage = vec![usize::MAX; ns];
        for nodes in &plan.subtrees {
            for &s in nodes {
                assert_eq!(stage[s], usize::MAX);
                stage[s] = 0;
            }
        }
        for (l, nodes) in plan.levels.iter().enumerate() {
            for &s in nodes {
                assert_eq!(stage[s], usize::MAX);
                stage[s] = l + 1;
            }
        }
        assert!(stage.iter().all(|&t| t != usize::MAX));
        for s in 0..ns {
            for &d in plan.updaters(s) {
                assert!(d < s);
                if stage[s] == 0 {
                    // Within one subtree.
                    assert_eq!(stage[d], 0);
                    let t = plan.subtrees.iter().position(|n| n.contains(&s));
                    assert!(plan.subtrees[t.unwrap()].contains(&d));
                } else {
                    assert!(stage[d] < stage[s], "supernode {s} reads {d}");
                }
            }
        }
    }

    #[test]
    fn the_factor_is_bit_identical_for_one_and_two_threads() {
        let lap = operator(real_or_bar("samba", 5));
        let (_, one) = l_values(&lap, true, 1);
        let (_, two) = l_values(&lap, true, 2);
        assert!(one.len() == two.len());
        let differ = one
            .iter()
            .zip(&two)
            .filter(|(a, b)| a.to_bits() != b.to_bits());
        assert_eq!(differ.count(), 0, "1 and 2 threads give different bits");
    }

    #[test]
    fn the_factor_agrees_with_faers_to_rounding() {
        for name in ["elastic-cow", "horse-gallop"] {
            let lap = operator(real_or_bar(name, 4));
            let (ours, l) = l_values(&lap, true, 2);
            let (faers, reference) = l_values(&lap, false, 1);
            assert_eq!(ours.analysis.perm, faers.analysis.perm);
            assert_eq!(l.len(), reference.len());
            // Entry-wise, relative to the largest entry of L (an entry may
            // be a small result of cancellation).
            let scale = reference.iter().fold(0.0f64, |m, &x| m.max(x.abs()));
            let worst = l
                .iter()
                .zip(&reference)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0f64, f64::max);
            assert!(
                worst <= 1e-12 * scale,
                "{name}: max |L - L_faer| = {worst:.3e}, max |L| = {scale:.3e}"
            );
            let differ = l.iter().zip(&reference).filter(|(a, b)| a != b).count();
            eprintln!(
                "{name}: {differ} of {} entries differ, max diff {worst:.2e} (scale {scale:.2e})",
                l.len()
            );
        }
    }

    #[test]
    fn a_failing_pivot_is_named_as_the_sequential_factorisation_names_it() {
        // A = diag(a) with two negative entries: faer's sequential
        // factorisation names the first of them in elimination order; the
        // parallel one must name the same, for any number of threads.
        let n = 300;
        let p = crate::sparse::SparsityPattern::new(n, (0..=n).collect(), (0..n as u32).collect())
            .unwrap();
        let a: Vec<f64> = (0..n)
            .map(|i| {
                if i == 41 || i == 217 {
                    -1.0
                } else {
                    1.0 + i as f64
                }
            })
            .collect();
        let minus_a: Vec<f64> = a.iter().map(|x| -x).collect();
        let s = crate::sparse::CsrMatrix::new(Arc::new(p), minus_a).unwrap();
        let mass = vec![0.0; n];
        let spec = SystemSpec {
            stiffness: &s,
            mass: &mass,
            alpha: 0.0,
            diagonal: Diagonal::None,
            free: None,
            n_vertices: None,
        };
        let message = |parallel: bool, threads: usize| {
            let opts = FactorOptions {
                parallel,
                ..FactorOptions::default()
            };
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let err = pool.install(|| Factor::new(&spec, &opts)).unwrap_err();
            assert_eq!(err.kind(), crate::error::ErrorKind::NotPositiveDefinite);
            err.to_string()
        };
        let sequential = message(false, 1);
        assert!(
            sequential.contains("unknown 41 ") || sequential.contains("unknown 217 "),
            "{sequential}"
        );
        assert_eq!(message(true, 1), sequential);
        assert_eq!(message(true, 2), sequential);
    }
}
