//! Sparse Cholesky factorisation of the SPD systems of SPEC §5,
//! `A = alpha M - S + diag(d)`, optionally restricted to a subset of free
//! unknowns (the others held at given values, SPEC §6 region of interest).
//!
//! The work is split as the solvers use it: [`Factor::new`] orders the free
//! unknowns (METIS nested dissection by default) and runs faer's symbolic
//! analysis once; [`Factor::refactor`] redoes only the numeric LLᵀ for a new
//! `alpha` or `d` on the same pattern, sharing the analysis through an `Arc`;
//! [`Factor::solve_into`] solves many columns at once and may be called from
//! many threads on one `&Factor`.
//!
//! faer receives the matrix already permuted (with the identity ordering), so
//! the permutation is applied once per analysis, not per numeric
//! factorisation, and the pivot check below can read the permuted diagonal.

mod dense_scratch;
mod metis;
mod numeric;
mod ordering;
#[cfg(test)]
mod progress_tests;
mod solve;
mod system;

pub use dense_scratch::prepare_dense_kernel_scratch;

use std::sync::Arc;

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::{LltError, LltRegularization};
use faer::sparse::linalg::cholesky::{
    CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw, SymmetricOrdering,
    factorize_symbolic_cholesky, simplicial, supernodal,
};
use faer::sparse::linalg::{SupernodalThreshold, SymbolicSupernodalParams};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};

use crate::error::{Error, ErrorKind, Result, try_vec};
use crate::sparse::CsrMatrix;

use system::{FreeSet, HeldCoupling, NONE, PermutedPattern};

/// A pivot `L_jj^2` at most `PIVOT_TOLERANCE_PER_UNKNOWN * n` times the
/// diagonal entry `A_jj` it came from (`n` free unknowns) means the matrix is
/// singular to working precision. On a singular system (alpha = 0 and a
/// component without `d`) the last pivot of the component is pure rounding,
/// of either sign; faer only rejects pivots `<= 0`, so a positive rounding
/// pivot would give a finite but meaningless solve. Measured rounding pivots:
/// 7.6e-17 to 9.5e-14 relative on the bar (n = 2.3k), 6.7e-14 (METIS) and
/// 2.1e-13 (AMD) on elastic-cow (n = 70k), i.e. at most 0.02 n eps; the
/// threshold, 64 n eps, leaves a margin of over 1000. A genuine pivot that
/// small means a condition number beyond ~1e8 (n = 400k).
pub const PIVOT_TOLERANCE_PER_UNKNOWN: f64 = 64.0 * f64::EPSILON;

/// Fill-reducing ordering of the free unknowns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ordering {
    /// METIS nested dissection of the free-unknown graph.
    Metis,
    /// METIS nested dissection of one frame's mesh graph (`V` vertices, from
    /// [`SystemSpec::n_vertices`]), each vertex's `K` copies numbered
    /// consecutively. Cheaper to compute; needs a frame structure.
    MetisFrameGraph,
    /// faer's approximate minimum degree.
    Amd,
}

/// How to factorise. Default: METIS, supernodal, sequential. This measured
/// fastest end to end (analysis + numeric) on the two large shared
/// sequences, with the least fill. `MetisFrameGraph` won only on the small
/// cow, and `Par::rayon` gave no gain on 2 cores (see `docs/BENCHMARKS.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FactorOptions {
    /// Fill-reducing ordering.
    pub ordering: Ordering,
    /// Supernodal (blocked, dense kernels) rather than simplicial LLᵀ.
    pub supernodal: bool,
    /// Use the rayon pool for the numeric factorisation. Supernodal: meshseq's
    /// own supernodal LLᵀ factorises independent subtrees of the supernodal
    /// elimination tree in parallel, and the largest supernodes above them
    /// run faer's dense kernels with `Par::rayon`. Simplicial: faer's numeric
    /// factorisation with `Par::rayon`. `false`: faer's sequential numeric
    /// factorisation. The dense kernels of the solves use the
    /// same `Par`; supernodal solves run independent subtrees on the pool
    /// either way. Results do not depend on the thread count.
    ///
    /// Not the default although it measured faster on a quiet machine
    /// (docs/BENCHMARKS.md). faer's dense kernels, which both modes run,
    /// allocate a per-thread scratch buffer (twice the L3 cache) on a
    /// thread's first large product, infallibly: a thread that has not made
    /// it aborts the process when memory is short, where the library's own
    /// allocations fail with [`ErrorKind::OutOfMemory`](crate::ErrorKind).
    /// The parallel mode runs them on every worker thread; a pool whose
    /// threads call [`prepare_dense_kernel_scratch`] when they start (the C
    /// library's does) has them made up front.
    pub parallel: bool,
}

impl Default for FactorOptions {
    fn default() -> Self {
        FactorOptions {
            ordering: Ordering::Metis,
            supernodal: true,
            parallel: false,
        }
    }
}

/// The stage of a factorisation reported to its progress callback
/// ([`Factor::new_with_progress`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FactorStage {
    /// The fill-reducing ordering and faer's symbolic analysis: `total = 2`,
    /// `done = 0` before the ordering, `1` after it, `2` after the symbolic
    /// analysis.
    Analysis,
    /// The numeric LLᵀ. meshseq's own supernodal factorisation
    /// ([`FactorOptions::parallel`] with [`FactorOptions::supernodal`])
    /// counts supernodes (`total` of them), reported after its independent
    /// subtrees and after every level of the supernodes above them. faer's
    /// numeric factorisation (sequential or simplicial) is one call:
    /// `total = 1`, reported before (`done = 0`) and after it (`done = 1`).
    /// The last report (`done = total`) comes once the pivots are checked.
    Numeric,
}

/// Reported to the progress callback of [`Factor::new_with_progress`] and
/// [`Factor::refactor_with_progress`]; returning `false` cancels
/// ([`ErrorKind::Cancelled`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FactorProgress {
    /// The stage running.
    pub stage: FactorStage,
    /// Units of the stage done (see [`FactorStage`]).
    pub done: usize,
    /// Units of the stage in all.
    pub total: usize,
}

/// The progress callback of a factorisation, if any.
type FactorCallback<'a, 'b> = &'a mut Option<&'b mut dyn FnMut(FactorProgress) -> bool>;

/// Calls `progress` (if any): the error when it asks to stop.
fn report(progress: FactorCallback, stage: FactorStage, done: usize, total: usize) -> Result<()> {
    let Some(cb) = progress.as_deref_mut() else {
        return Ok(());
    };
    if cb(FactorProgress { stage, done, total }) {
        Ok(())
    } else {
        Err(cancelled(stage, done, total))
    }
}

fn cancelled(stage: FactorStage, done: usize, total: usize) -> Error {
    let at = match stage {
        FactorStage::Analysis => format!(
            "the analysis stage (ordering and symbolic analysis), at step {done} of {total}"
        ),
        FactorStage::Numeric => format!("the numeric stage, at {done} of {total}"),
    };
    Error::new(
        ErrorKind::Cancelled,
        format!("factorisation cancelled by the progress callback in {at}"),
    )
}

/// Extra non-negative diagonal `d` (soft constraints), over global unknowns.
/// Entries on held unknowns do not enter the free system and are ignored.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Diagonal<'a> {
    /// `d = 0`.
    #[default]
    None,
    /// `d` given in full: `n_total` entries.
    Full(&'a [f64]),
    /// `d[indices[p]] += weights[p]` (equal lengths; repeated indices add up).
    Sparse {
        /// Global unknown indices, each `< n_total`.
        indices: &'a [u32],
        /// One weight per index.
        weights: &'a [f64],
    },
}

/// The system `A = alpha M - S + diag(d)` restricted to the free unknowns.
#[derive(Debug, Clone, Copy)]
pub struct SystemSpec<'a> {
    /// `S`: `n_total x n_total`, symmetric, negative semi-definite (the
    /// operator's stiffness `W`, or ARAP's `W+`).
    pub stiffness: &'a CsrMatrix,
    /// Diagonal mass `M`: `n_total` finite entries `>= 0`.
    pub mass: &'a [f64],
    /// `alpha >= 0`, finite.
    pub alpha: f64,
    /// Extra diagonal `d >= 0`.
    pub diagonal: Diagonal<'a>,
    /// The free unknowns (strictly increasing global indices); `None`: all.
    pub free: Option<&'a [u32]>,
    /// `V` when unknowns are frame-major (`u = k*V + i`): errors then name
    /// (frame, vertex), and [`Ordering::MetisFrameGraph`] becomes available.
    pub n_vertices: Option<usize>,
}

/// Everything that depends only on the pattern and `S`: shared by all
/// numeric factorisations of one [`Factor::new`].
struct Analysis {
    free: FreeSet,
    n_vertices: Option<usize>,
    /// `perm[new] = free index`, `perm_inv[free index] = new`.
    perm: Vec<usize>,
    /// The permuted pattern, one triangle: the lower for a supernodal
    /// factorisation, the upper for a simplicial one (what faer reads).
    pattern: SymbolicSparseColMat<usize>,
    /// Diagonal positions in the permuted pattern's values.
    diag: Vec<usize>,
    /// `-S` on the permuted pattern (zero at added diagonals).
    minus_s: Vec<f64>,
    /// `M` of the free unknowns, in permuted order.
    mass: Vec<f64>,
    held: HeldCoupling,
    chol: SymbolicCholesky<usize>,
    /// How supernodal solves split the elimination tree (`None`: simplicial).
    solve_plan: Option<solve::SolvePlan>,
    /// How the parallel numeric factorisation splits it (`None`: simplicial,
    /// or sequential options).
    numeric_plan: Option<numeric::NumericPlan>,
    /// Structural nnz(L), diagonal included (exact column counts, no
    /// supernode padding: comparable with CHOLMOD's `lnz`).
    fill: usize,
    par: Par,
}

/// A numeric Cholesky factor `P A P^T = L L^T` of the free system
/// (`n x n`, `n` free unknowns). `Send + Sync`; solves take `&self`.
pub struct Factor {
    analysis: Arc<Analysis>,
    l_values: Vec<f64>,
}

impl std::fmt::Debug for Factor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Factor")
            .field("n", &self.n())
            .field("fill", &self.fill())
            .finish_non_exhaustive()
    }
}

fn mismatch(what: &str, got: usize, want: usize) -> Error {
    Error::new(
        ErrorKind::DimensionMismatch,
        format!("{what} has {got} entries, expected {want}"),
    )
}

fn oom(what: &str) -> Error {
    Error::new(ErrorKind::OutOfMemory, format!("{what}: allocation failed"))
}

fn check_alpha(alpha: f64) -> Result<()> {
    if alpha.is_finite() && alpha >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid_argument(format!(
            "alpha must be finite and >= 0, got {alpha}"
        )))
    }
}

fn check_nonneg(values: &[f64], what: &str) -> Result<()> {
    match values.iter().position(|x| !(x.is_finite() && *x >= 0.0)) {
        None => Ok(()),
        Some(p) => Err(Error::invalid_argument(format!(
            "{what}[{p}] must be finite and >= 0, got {}",
            values[p]
        ))),
    }
}

/// `S` must be square of `n_total`, finite and symmetric (to rounding: the
/// factorisation reads one triangle, the held coupling the rows).
fn check_stiffness(s: &CsrMatrix) -> Result<()> {
    let p = s.pattern();
    for i in 0..s.n() {
        for q in p.indptr()[i]..p.indptr()[i + 1] {
            let j = p.indices()[q] as usize;
            let a = s.values()[q];
            let t = p.position(j, i).map(|t| s.values()[t]);
            let symmetric = t.is_some_and(|b| (a - b).abs() <= 1e-12 * a.abs().max(b.abs()));
            if !a.is_finite() || !symmetric {
                return Err(Error::invalid_argument(format!(
                    "stiffness must be finite and symmetric: entry ({i}, {j}) = {a}, \
                     ({j}, {i}) = {t:?}"
                )));
            }
        }
    }
    Ok(())
}

fn check_free(free: &[u32], n_total: usize) -> Result<()> {
    if let Some(p) = free.windows(2).position(|w| w[0] >= w[1]) {
        return Err(Error::invalid_argument(format!(
            "free unknowns must be strictly increasing: free[{p}] = {}, free[{}] = {}",
            free[p],
            p + 1,
            free[p + 1]
        )));
    }
    if let Some(&last) = free.last().filter(|&&u| u as usize >= n_total) {
        return Err(Error::invalid_argument(format!(
            "free unknown {last} is out of range (n = {n_total})"
        )));
    }
    Ok(())
}

fn validate(spec: &SystemSpec) -> Result<()> {
    let n_total = spec.stiffness.n();
    if spec.mass.len() != n_total {
        return Err(mismatch("mass", spec.mass.len(), n_total));
    }
    check_nonneg(spec.mass, "mass")?;
    check_alpha(spec.alpha)?;
    if let Some(free) = spec.free {
        check_free(free, n_total)?;
    }
    if let Some(v) = spec.n_vertices
        && (v == 0 || n_total % v != 0)
    {
        return Err(Error::new(
            ErrorKind::DimensionMismatch,
            format!("n_vertices = {v} does not divide the stiffness size {n_total}"),
        ));
    }
    check_stiffness(spec.stiffness)
}

impl Analysis {
    fn new(spec: &SystemSpec, opts: &FactorOptions, progress: FactorCallback) -> Result<Analysis> {
        let s = spec.stiffness;
        let free = FreeSet::new(s.n(), spec.free);
        report(progress, FactorStage::Analysis, 0, 2)?;
        let (perm, fill) = order(spec, opts, &free)?;
        report(progress, FactorStage::Analysis, 1, 2)?;
        let perm_inv = ordering::inverse(&perm);
        let pp: PermutedPattern = system::permuted_pattern(s, &free, &perm, &perm_inv);
        let n = perm.len();
        let chol = symbolic(&pp, n, opts.supernodal)?;
        let pp = pp.triangle(matches!(chol.raw(), SymbolicCholeskyRaw::Supernodal(_)));
        let minus_s = pp
            .src
            .iter()
            .map(|&q| if q == NONE { 0.0 } else { -s.values()[q] })
            .collect();
        let mass = perm.iter().map(|&f| spec.mass[free.global(f)]).collect();
        let held = system::held_coupling(s, &free);
        let pattern = SymbolicSparseColMat::new_checked(n, n, pp.col_ptr, None, pp.row_idx);
        let solve_plan = match chol.raw() {
            SymbolicCholeskyRaw::Supernodal(sn) => Some(solve::SolvePlan::new(sn)),
            SymbolicCholeskyRaw::Simplicial(_) => None,
        };
        let numeric_plan = match chol.raw() {
            SymbolicCholeskyRaw::Supernodal(sn) if opts.parallel => {
                Some(numeric::NumericPlan::new(sn))
            }
            _ => None,
        };
        report(progress, FactorStage::Analysis, 2, 2)?;
        Ok(Analysis {
            free,
            n_vertices: spec.n_vertices,
            perm,
            pattern,
            diag: pp.diag,
            minus_s,
            mass,
            held,
            chol,
            solve_plan,
            numeric_plan,
            fill,
            par: if opts.parallel {
                Par::rayon(0)
            } else {
                Par::Seq
            },
        })
    }

    fn n(&self) -> usize {
        self.perm.len()
    }

    /// `d` of the free unknowns in permuted order.
    fn permuted_diagonal(&self, d: Diagonal) -> Result<Vec<f64>> {
        let n_total = self.free.n_total;
        let mut out = try_vec(self.n(), 0.0)?;
        match d {
            Diagonal::None => {}
            Diagonal::Full(d) => {
                if d.len() != n_total {
                    return Err(mismatch("diagonal", d.len(), n_total));
                }
                check_nonneg(d, "diagonal")?;
                for (c, &f) in self.perm.iter().enumerate() {
                    out[c] = d[self.free.global(f)];
                }
            }
            Diagonal::Sparse { indices, weights } => {
                if weights.len() != indices.len() {
                    return Err(mismatch("diagonal weights", weights.len(), indices.len()));
                }
                check_nonneg(weights, "diagonal weights")?;
                let inv = ordering::inverse(&self.perm);
                for (p, (&u, &w)) in indices.iter().zip(weights).enumerate() {
                    let u = u as usize;
                    if u >= n_total {
                        return Err(Error::invalid_argument(format!(
                            "diagonal index [{p}] = {u} is out of range (n = {n_total})"
                        )));
                    }
                    if let Some(f) = self.free.free_index(u) {
                        out[inv[f]] += w;
                    }
                }
            }
        }
        Ok(out)
    }

    /// The values of `P A P^T` on the permuted pattern.
    fn values(&self, alpha: f64, d: &[f64]) -> Result<Vec<f64>> {
        let mut v = Vec::new();
        v.try_reserve_exact(self.minus_s.len())?;
        v.extend_from_slice(&self.minus_s);
        for (c, &q) in self.diag.iter().enumerate() {
            v[q] += alpha * self.mass[c] + d[c];
        }
        Ok(v)
    }

    /// Names permuted unknown `c` as the caller knows it.
    fn describe(&self, c: usize) -> String {
        let u = self.free.global(self.perm[c]);
        match self.n_vertices {
            Some(v) => format!("unknown {u} (frame {}, vertex {})", u / v, u % v),
            None => format!("unknown {u}"),
        }
    }

    fn not_pd(&self, c: usize, detail: String) -> Error {
        Error::new(
            ErrorKind::NotPositiveDefinite,
            format!(
                "matrix is not positive definite: {} has pivot {detail} \
                 (singular or indefinite: does every connected component have alpha > 0 \
                 or a positive d?)",
                self.describe(c)
            ),
        )
    }

    fn numeric(&self, alpha: f64, d: Diagonal, progress: FactorCallback) -> Result<Vec<f64>> {
        check_alpha(alpha)?;
        let d = self.permuted_diagonal(d)?;
        let values = self.values(alpha, &d)?;
        let mut l = try_vec(self.chol.len_val(), 0.0)?;
        let a = SparseColMatRef::new(self.pattern.as_ref(), &values);
        if let (SymbolicCholeskyRaw::Supernodal(sn), Some(plan)) =
            (self.chol.raw(), &self.numeric_plan)
        {
            let total = sn.n_supernodes();
            report(progress, FactorStage::Numeric, 0, total)?;
            // The last report waits for the pivot check below.
            let mut step = |done: usize| {
                done == total
                    || progress.as_deref_mut().is_none_or(|cb| {
                        cb(FactorProgress {
                            stage: FactorStage::Numeric,
                            done,
                            total,
                        })
                    })
            };
            numeric::factorize(sn, plan, a, &mut l, self.par, &mut step).map_err(|f| match f {
                numeric::Failure::Pivot(c) => self.not_pd(c, "<= 0".into()),
                numeric::Failure::Stopped(done) => cancelled(FactorStage::Numeric, done, total),
            })?;
            self.check_pivots(&l, &values)?;
            report(progress, FactorStage::Numeric, total, total)?;
            return Ok(l);
        }
        report(progress, FactorStage::Numeric, 0, 1)?;
        let req = self
            .chol
            .factorize_numeric_llt_scratch::<f64>(self.par, Default::default());
        let mut mem = MemBuffer::try_new(req).map_err(|_| oom("factorisation workspace"))?;
        // The stored triangle is the one faer reads, so no copy is made;
        // faer's simplicial kernel reports the failing column plus one.
        let (side, shift) = match self.chol.raw() {
            SymbolicCholeskyRaw::Simplicial(_) => (Side::Upper, 1),
            SymbolicCholeskyRaw::Supernodal(_) => (Side::Lower, 0),
        };
        let result = self.chol.factorize_numeric_llt(
            &mut l,
            a,
            side,
            LltRegularization::default(),
            self.par,
            MemStack::new(&mut mem),
            Default::default(),
        );
        if let Err(LltError::NonPositivePivot { index }) = result {
            return Err(self.not_pd(index.saturating_sub(shift), "<= 0".into()));
        }
        self.check_pivots(&l, &values)?;
        report(progress, FactorStage::Numeric, 1, 1)?;
        Ok(l)
    }

    /// Rejects a pivot that is rounding noise (see [`PIVOT_TOLERANCE_PER_UNKNOWN`]);
    /// the first such column in elimination order is named.
    fn check_pivots(&self, l: &[f64], values: &[f64]) -> Result<()> {
        let diag = l_diagonal(&self.chol, l);
        let tol = PIVOT_TOLERANCE_PER_UNKNOWN * self.n().max(1) as f64;
        for (c, &ljj) in diag.iter().enumerate() {
            let ajj = values[self.diag[c]];
            // NaN compares as "not greater": also rejected.
            let pivot_ok =
                (ljj * ljj).partial_cmp(&(tol * ajj)) == Some(std::cmp::Ordering::Greater);
            if !pivot_ok {
                return Err(self.not_pd(
                    c,
                    format!(
                        "{:.3e} relative to its diagonal entry {ajj:.6e}",
                        ljj * ljj / ajj
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// The ordering of the free unknowns, postordered (`perm[new] = free index`),
/// and the structural nnz(L) it gives.
fn order(spec: &SystemSpec, opts: &FactorOptions, free: &FreeSet) -> Result<(Vec<usize>, usize)> {
    let s = spec.stiffness;
    let n = free.n();
    let perm = match opts.ordering {
        Ordering::Metis => ordering::metis(&system::free_graph(s, free))?,
        Ordering::Amd => ordering::amd_order(&system::free_graph(s, free))?,
        Ordering::MetisFrameGraph => {
            let v = spec.n_vertices.ok_or_else(|| {
                Error::invalid_argument("Ordering::MetisFrameGraph needs SystemSpec::n_vertices")
            })?;
            let spatial = system::spatial_graph(s, v);
            ordering::metis_frame_graph(&spatial, s.n() / v, |u| free.free_index(u), n)?
        }
    };
    let inv = ordering::inverse(&perm);
    let pp = system::permuted_pattern(s, free, &perm, &inv);
    ordering::postorder(&perm, &pp.col_ptr, &pp.row_idx)
}

/// faer's symbolic analysis of the (already permuted) pattern.
fn symbolic(pp: &PermutedPattern, n: usize, supernodal: bool) -> Result<SymbolicCholesky<usize>> {
    let a =
        faer::sparse::SymbolicSparseColMatRef::new_checked(n, n, &pp.col_ptr, None, &pp.row_idx);
    let params = CholeskySymbolicParams {
        supernodal_flop_ratio_threshold: if supernodal {
            SupernodalThreshold::FORCE_SUPERNODAL
        } else {
            SupernodalThreshold::FORCE_SIMPLICIAL
        },
        supernodal_params: SymbolicSupernodalParams::default(),
        ..Default::default()
    };
    factorize_symbolic_cholesky(a, Side::Upper, SymmetricOrdering::Identity, params)
        .map_err(|e| Error::new(ErrorKind::OutOfMemory, format!("symbolic analysis: {e:?}")))
}

/// The diagonal of `L`.
fn l_diagonal(chol: &SymbolicCholesky<usize>, l: &[f64]) -> Vec<f64> {
    match chol.raw() {
        SymbolicCholeskyRaw::Simplicial(s) => {
            // faer stores each column's diagonal entry first.
            s.col_ptr()[..s.ncols()].iter().map(|&p| l[p]).collect()
        }
        SymbolicCholeskyRaw::Supernodal(s) => {
            let f = supernodal::SupernodalLltRef::new(s, l);
            let mut d = Vec::with_capacity(s.nrows());
            for k in 0..s.n_supernodes() {
                let val = f.supernode(k).val();
                d.extend((0..val.ncols()).map(|j| val[(j, j)]));
            }
            d
        }
    }
}

impl Factor {
    /// Orders, analyses and factorises the free system of `spec`.
    ///
    /// Errors: [`ErrorKind::DimensionMismatch`] for a `mass`, `diagonal` or
    /// `n_vertices` of the wrong size; [`ErrorKind::InvalidArgument`] for a
    /// negative or non-finite `alpha`, `mass` or `d`, an unsorted or
    /// out-of-range `free`, a non-symmetric `stiffness`;
    /// [`ErrorKind::NotPositiveDefinite`] naming the failing unknown (as
    /// frame and vertex when `n_vertices` is given).
    pub fn new(spec: &SystemSpec, opts: &FactorOptions) -> Result<Factor> {
        Self::build(spec, opts, None)
    }

    /// [`new`](Self::new), reporting progress: `progress` is called on the
    /// calling thread, sequentially, in the stages of [`FactorStage`] —
    /// [`Analysis`](FactorStage::Analysis) (`0`, `1`, `2` of 2), then
    /// [`Numeric`](FactorStage::Numeric) from `done = 0` to `done = total`
    /// (the factor complete). Arguments are validated before the first
    /// call. Returning `false` from any call cancels with
    /// [`ErrorKind::Cancelled`], the message naming the stage; nothing is
    /// returned. The factor is bit-identical to the one [`new`](Self::new)
    /// computes (and, as that one, for any thread count).
    ///
    /// Errors: those of [`new`](Self::new), and `Cancelled`.
    pub fn new_with_progress(
        spec: &SystemSpec,
        opts: &FactorOptions,
        progress: &mut dyn FnMut(FactorProgress) -> bool,
    ) -> Result<Factor> {
        Self::build(spec, opts, Some(progress))
    }

    fn build(
        spec: &SystemSpec,
        opts: &FactorOptions,
        mut progress: Option<&mut dyn FnMut(FactorProgress) -> bool>,
    ) -> Result<Factor> {
        validate(spec)?;
        let analysis = Arc::new(Analysis::new(spec, opts, &mut progress)?);
        let l_values = analysis.numeric(spec.alpha, spec.diagonal, &mut progress)?;
        Ok(Factor { analysis, l_values })
    }

    /// A factorisation of `alpha M - S + diag(d)` on the same free set and
    /// `S`: only the numeric part is redone, the analysis is shared.
    pub fn refactor(&self, alpha: f64, diagonal: Diagonal) -> Result<Factor> {
        self.refactor_from(alpha, diagonal, None)
    }

    /// [`refactor`](Self::refactor), reporting the
    /// [`Numeric`](FactorStage::Numeric) stage to `progress` as
    /// [`new_with_progress`](Self::new_with_progress) does (there is no
    /// analysis stage); `false` cancels with [`ErrorKind::Cancelled`].
    pub fn refactor_with_progress(
        &self,
        alpha: f64,
        diagonal: Diagonal,
        progress: &mut dyn FnMut(FactorProgress) -> bool,
    ) -> Result<Factor> {
        self.refactor_from(alpha, diagonal, Some(progress))
    }

    fn refactor_from(
        &self,
        alpha: f64,
        diagonal: Diagonal,
        mut progress: Option<&mut dyn FnMut(FactorProgress) -> bool>,
    ) -> Result<Factor> {
        let l_values = self.analysis.numeric(alpha, diagonal, &mut progress)?;
        Ok(Factor {
            analysis: Arc::clone(&self.analysis),
            l_values,
        })
    }

    /// Number of free unknowns `n` (the size of the solved system).
    pub fn n(&self) -> usize {
        self.analysis.n()
    }

    /// Number of global unknowns `n_total` (the size of `S`).
    pub fn n_total(&self) -> usize {
        self.analysis.free.n_total
    }

    /// The free unknowns (`n` strictly increasing global indices); `None`
    /// when all unknowns are free.
    pub fn free(&self) -> Option<&[u32]> {
        self.analysis.free.free.as_deref()
    }

    /// Structural nnz(L), diagonal included: the exact column counts of the
    /// ordering, not counting the explicit zeros that relaxed supernodes store.
    pub fn fill(&self) -> usize {
        self.analysis.fill
    }

    /// Number of `f64` values stored for `L` (at least [`Factor::fill`]).
    pub fn stored_values(&self) -> usize {
        self.l_values.len()
    }

    /// Whether this factor shares its symbolic analysis with `other`.
    pub fn shares_analysis_with(&self, other: &Factor) -> bool {
        Arc::ptr_eq(&self.analysis, &other.analysis)
    }

    /// Solves `A X = B` for `nrhs` columns: `rhs` and `out` are column-major
    /// `n x nrhs` over the free unknowns (in the order of [`Factor::free`]).
    pub fn solve_into(&self, rhs: &[f64], out: &mut [f64], nrhs: usize) -> Result<()> {
        let n = self.n();
        let want = crate::error::checked_mul(n, nrhs, "n * nrhs")?;
        if rhs.len() != want {
            return Err(mismatch("rhs", rhs.len(), want));
        }
        if out.len() != want {
            return Err(mismatch("out", out.len(), want));
        }
        if want == 0 {
            return Ok(());
        }
        let perm = &self.analysis.perm;
        let mut x = try_vec(want, 0.0)?;
        // Supernodal solves run on row-major right-hand sides (see `solve.rs`),
        // simplicial ones on faer's column-major layout.
        let row_major = matches!(self.analysis.chol.raw(), SymbolicCholeskyRaw::Supernodal(_));
        let at = |c: usize, col: usize| {
            if row_major {
                c * nrhs + col
            } else {
                col * n + c
            }
        };
        for (col, bc) in rhs.chunks_exact(n).enumerate() {
            for (c, &f) in perm.iter().enumerate() {
                x[at(c, col)] = bc[f];
            }
        }
        self.solve_permuted(&mut x, nrhs)?;
        for (col, oc) in out.chunks_exact_mut(n).enumerate() {
            for (c, &f) in perm.iter().enumerate() {
                oc[f] = x[at(c, col)];
            }
        }
        Ok(())
    }

    /// Solves `A X = B` and returns `X` (column-major `n x nrhs`).
    pub fn solve(&self, rhs: &[f64], nrhs: usize) -> Result<Vec<f64>> {
        let mut out = try_vec(rhs.len(), 0.0)?;
        self.solve_into(rhs, &mut out, nrhs)?;
        Ok(out)
    }

    /// `L L^T x = b` in permuted order, in place, with a per-call workspace
    /// (`x`: row-major `n x nrhs` for a supernodal factor, column-major for
    /// a simplicial one).
    fn solve_permuted(&self, x: &mut [f64], nrhs: usize) -> Result<()> {
        let a = &self.analysis;
        let n = a.n();
        match a.chol.raw() {
            SymbolicCholeskyRaw::Simplicial(s) => {
                let req = s.solve_in_place_scratch::<f64>(nrhs);
                let mut mem = MemBuffer::try_new(req).map_err(|_| oom("solve workspace"))?;
                simplicial::SimplicialLltRef::new(s, &self.l_values).solve_in_place_with_conj(
                    Conj::No,
                    MatMut::from_column_major_slice_mut(x, n, nrhs),
                    a.par,
                    MemStack::new(&mut mem),
                );
            }
            SymbolicCholeskyRaw::Supernodal(s) => {
                let plan = a.solve_plan.as_ref().ok_or_else(|| {
                    Error::new(
                        ErrorKind::Internal,
                        "supernodal factor without a solve plan",
                    )
                })?;
                solve::supernodal_solve(s, plan, &self.l_values, x, nrhs, a.par);
            }
        }
        Ok(())
    }

    /// Moves the held unknowns' coupling to the right-hand side:
    /// `rhs_free -= A[free, held] x_held`, i.e. `rhs_free += S[free, held] x_held`
    /// (`alpha M` and `d` are diagonal, so they never couple free to held).
    ///
    /// `x_full`: column-major `n_total x nrhs` (only held rows are read);
    /// `rhs_free`: column-major `n x nrhs`. A no-op when all unknowns are free.
    pub fn held_rhs_correction(
        &self,
        x_full: &[f64],
        rhs_free: &mut [f64],
        nrhs: usize,
    ) -> Result<()> {
        let (n, n_total) = (self.n(), self.n_total());
        let want_x = crate::error::checked_mul(n_total, nrhs, "n_total * nrhs")?;
        let want_b = crate::error::checked_mul(n, nrhs, "n * nrhs")?;
        if x_full.len() != want_x {
            return Err(mismatch("x_full", x_full.len(), want_x));
        }
        if rhs_free.len() != want_b {
            return Err(mismatch("rhs_free", rhs_free.len(), want_b));
        }
        if n == 0 || n_total == 0 {
            return Ok(());
        }
        let h = &self.analysis.held;
        if h.col.is_empty() {
            return Ok(());
        }
        for (bc, xc) in rhs_free
            .chunks_exact_mut(n)
            .zip(x_full.chunks_exact(n_total))
        {
            for (f, b) in bc.iter_mut().enumerate() {
                let r = h.ptr[f]..h.ptr[f + 1];
                *b += h.col[r.clone()]
                    .iter()
                    .zip(&h.s_val[r])
                    .map(|(&j, &s)| s * xc[j as usize])
                    .sum::<f64>();
            }
        }
        Ok(())
    }
}
