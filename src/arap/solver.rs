//! The alternating ARAP iteration (SPEC §6) on any weighted graph of points
//! in R^D: the static key-frame editor uses it with D = 3 on one frame, the
//! space-time session with D = 4 on the region of interest x window.
//!
//! Unknowns are `0..n`; the graph holds each edge in both directions with
//! its (clamped, `>= 0`) weight. The system matrix `A = L + diag(kappa on
//! anchors)` (`L` the graph Laplacian) is factorised once by
//! [`crate::factor`] and reused by every global step, which is solved in
//! increment form `X' <- X' + A^-1 r` with the residual `r` assembled edge by
//! edge (SPEC §6), so that an unedited problem has `r = 0` exactly.

use std::ops::Range;
use std::time::Instant;

use rayon::prelude::*;

use super::anderson::Anderson;
use super::graph::Graph;
use super::progress::{ArapStats, Progress, StopReason};
use super::rotation::{Mat, best_rotation, identity};
use super::rotation_smoothness::RotationSmoothness;
use crate::error::{Error, ErrorKind, Result};
use crate::factor::{Diagonal, Factor, FactorOptions, FactorProgress, Ordering, SystemSpec};

/// Unknowns per parallel chunk of the energy sum: fixed, so the sum's
/// association (hence its bits) does not depend on the thread count.
const SUM_CHUNK: usize = 4096;

/// With Anderson acceleration, the stopping rules apply from this iteration
/// on (the first accelerated attempt is the second iteration).
const MIN_ACCELERATED_ITERATIONS: usize = 2;

/// A prepared ARAP problem: the graph, the anchored unknowns and the
/// factorised system matrix. Targets and rest points are given per solve, so
/// changing them needs no refactorisation.
pub(crate) struct Prepared {
    graph: Graph,
    /// Anchored unknowns, strictly increasing.
    anchors: Vec<u32>,
    /// `kappa` per unknown (zero off the anchors).
    penalty: Vec<f64>,
    kappa: f64,
    factor: Factor,
    /// Wall-clock seconds of the factorisation.
    pub factor_seconds: f64,
}

impl Prepared {
    /// Checks that every component of `graph` has an anchor (else
    /// [`ErrorKind::Unanchored`], the message naming one of its unknowns
    /// through `describe`) and factorises `L + kappa diag(anchors)`.
    ///
    /// `frame_size`: `Some(m)` when the unknowns are frame-major blocks of
    /// `m` (space-time): the fill-reducing ordering is then computed on one
    /// frame's graph ([`Ordering::MetisFrameGraph`]), which measured about
    /// half the factorisation time of a full METIS ordering at 190k unknowns.
    pub fn new(
        graph: Graph,
        anchors: Vec<u32>,
        kappa: f64,
        frame_size: Option<usize>,
        describe: &dyn Fn(usize) -> String,
        progress: Option<&mut dyn FnMut(FactorProgress) -> bool>,
    ) -> Result<Prepared> {
        if !(kappa.is_finite() && kappa > 0.0) {
            return Err(Error::invalid_argument(format!(
                "kappa must be finite and > 0, got {kappa}"
            )));
        }
        let n = graph.n();
        let labels = graph.components();
        let count = labels.iter().map(|&l| l as usize + 1).max().unwrap_or(0);
        let mut anchored = vec![false; count];
        for &a in &anchors {
            anchored[labels[a as usize] as usize] = true;
        }
        if let Some(c) = anchored.iter().position(|&x| !x) {
            let a = labels.iter().position(|&l| l as usize == c).unwrap_or(0);
            return Err(Error::new(
                ErrorKind::Unanchored,
                format!(
                    "nothing anchors the part of the region containing {} \
                     ({} parts, {} anchored unknowns): add handles, a key frame \
                     or window-end / ROI-boundary anchors",
                    describe(a),
                    count,
                    anchors.len()
                ),
            ));
        }
        let mut penalty = vec![0.0; n];
        for &a in &anchors {
            penalty[a as usize] = kappa;
        }
        let start = Instant::now();
        let stiffness = graph.negative_laplacian()?;
        let mass = vec![0.0; n];
        let weights = vec![kappa; anchors.len()];
        let spec = SystemSpec {
            stiffness: &stiffness,
            mass: &mass,
            alpha: 0.0,
            diagonal: Diagonal::Sparse {
                indices: &anchors,
                weights: &weights,
            },
            free: None,
            n_vertices: frame_size,
        };
        let options = FactorOptions {
            ordering: match frame_size {
                Some(_) => Ordering::MetisFrameGraph,
                None => FactorOptions::default().ordering,
            },
            ..FactorOptions::default()
        };
        let factor = match progress {
            Some(cb) => Factor::new_with_progress(&spec, &options, cb)?,
            None => Factor::new(&spec, &options)?,
        };
        Ok(Prepared {
            graph,
            anchors,
            penalty,
            kappa,
            factor,
            factor_seconds: start.elapsed().as_secs_f64(),
        })
    }

    /// Number of unknowns.
    pub fn n(&self) -> usize {
        self.graph.n()
    }

    /// The anchored unknowns, strictly increasing.
    pub fn anchors(&self) -> &[u32] {
        &self.anchors
    }

    /// The penalty weight.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }
}

/// What one solve needs besides the prepared system.
pub(crate) struct SolveInput<'a, const D: usize> {
    /// Rest points `X`, `n` entries.
    pub rest: &'a [[f64; D]],
    /// A target per anchored unknown, in the order of [`Prepared::anchors`].
    pub targets: &'a [[f64; D]],
    /// The coordinates solved for (all `0..D`, or `1..4` with time fixed).
    pub solved: Range<usize>,
    /// The coordinates whose change is the stopping criterion (spatial ones).
    pub spatial: Range<usize>,
    /// Stop when the largest change of a spatial coordinate is below this.
    pub tolerance: f64,
    /// Or when the penalised objective decreased over the last iteration by
    /// less than this fraction of its value (`0`: rule off).
    pub objective_tolerance: f64,
    /// Start from these points and rotations (the previous solve of the same
    /// system) instead of the rest points with all `R = I`.
    pub start: Option<&'a Iterate<D>>,
    /// At most this many local/global iterations after the initial guess.
    pub max_iterations: usize,
    /// The SR-ARAP rotation coupling over the `n` unknowns, or `None` (ARAP).
    pub rotation_smoothness: Option<&'a RotationSmoothness>,
    /// Anderson acceleration with this history (`0`: the plain iteration).
    pub anderson: usize,
}

/// Where an iteration ended: the points and the rotations fitted to them
/// (`n` each), from which a later solve of the same system can start.
#[derive(Debug, Clone)]
pub(crate) struct Iterate<const D: usize> {
    /// Points `X'`.
    pub points: Vec<[f64; D]>,
    /// Rotations fitted to `points`.
    pub rotations: Vec<Mat<D>>,
    /// The right singular vectors of those fits (warm starts of the next).
    pub fit_starts: Vec<Mat<D>>,
}

/// Whether the stopping rule holds after the last global step: the largest
/// coordinate change, or the relative decrease of the objective (which needs
/// two objective values).
fn stop_rule(stats: &ArapStats, input_tolerance: f64, objective_tolerance: f64) -> StopReason {
    if let [.., before, after] = stats.objective[..] {
        let decrease = before - after;
        if decrease >= 0.0 && decrease < objective_tolerance * after.abs() {
            return StopReason::Objective;
        }
    }
    if stats
        .max_change
        .last()
        .is_some_and(|&c| c < input_tolerance)
    {
        return StopReason::Coordinates;
    }
    StopReason::IterationLimit
}

/// Runs the ARAP iteration: initial guess by one global solve with all
/// `R = I` (or with the rotations of `input.start`, from its points), then
/// local/global steps until the stopping rule. Returns where it ended and
/// the statistics (without the caller's own factorisation time, which
/// [`Prepared::factor_seconds`] holds).
pub(crate) fn solve<const D: usize>(
    prep: &Prepared,
    input: &SolveInput<D>,
    progress: Option<&mut dyn FnMut(Progress) -> bool>,
) -> Result<(Iterate<D>, ArapStats)> {
    let n = prep.n();
    if input.rest.len() != n
        || input.targets.len() != prep.anchors.len()
        || input.rotation_smoothness.is_some_and(|sm| sm.n() != n)
        || input.start.is_some_and(|s| {
            s.points.len() != n || s.rotations.len() != n || s.fit_starts.len() != n
        })
    {
        return Err(Error::new(
            ErrorKind::Internal,
            "ARAP solve: rest points, targets or rotation coupling do not match the prepared system",
        ));
    }
    let mut target = vec![[0.0; D]; n];
    for (&a, t) in prep.anchors.iter().zip(input.targets) {
        target[a as usize] = *t;
    }
    let mut stats = ArapStats::default();
    let (mut x, mut rot, mut warm) = match input.start {
        None => (
            input.rest.to_vec(),
            vec![identity(); n],
            vec![identity(); n],
        ),
        Some(start) => {
            // Coordinates not solved keep their rest values.
            let mut x = start.points.clone();
            for (xa, ra) in x.iter_mut().zip(input.rest) {
                for c in (0..D).filter(|c| !input.solved.contains(c)) {
                    xa[c] = ra[c];
                }
            }
            (x, start.rotations.clone(), start.fit_starts.clone())
        }
    };
    let mut rhs = vec![0.0; n * input.solved.len()];
    let mut delta = vec![0.0; rhs.len()];
    // Initial guess: R = I.
    global_step(
        prep, input, &target, &rot, &mut x, &mut rhs, &mut delta, &mut stats,
    )?;
    if input.anderson > 0 {
        accelerated(
            prep,
            input,
            &target,
            (&mut x, &mut rot, &mut warm),
            (&mut rhs, &mut delta),
            &mut stats,
            progress,
        )?;
    } else {
        plain(
            prep,
            input,
            &target,
            (&mut x, &mut rot, &mut warm),
            (&mut rhs, &mut delta),
            &mut stats,
            progress,
        )?;
    }
    stats.converged = stats.stopped_by != StopReason::IterationLimit;
    stats.constraint_residual = prep
        .anchors
        .iter()
        .map(|&a| {
            let a = a as usize;
            input
                .spatial
                .clone()
                .map(|c| (x[a][c] - target[a][c]).powi(2))
                .sum::<f64>()
                .sqrt()
        })
        .fold(0.0, f64::max);
    Ok((
        Iterate {
            points: x,
            rotations: rot,
            fit_starts: warm,
        },
        stats,
    ))
}

/// The points, rotations and rotation-fit warm starts being iterated.
type State<'s, const D: usize> = (
    &'s mut Vec<[f64; D]>,
    &'s mut Vec<Mat<D>>,
    &'s mut Vec<Mat<D>>,
);

/// The global step's right-hand side and increment buffers.
type Buffers<'s> = (&'s mut Vec<f64>, &'s mut Vec<f64>);

/// Records an iteration's energy and objective, applies the stopping rules
/// (from iteration `rules_from` on) and reports to the callback. Returns
/// whether the iteration is done; `Err(Cancelled)` when the callback asks.
fn record<const D: usize>(
    input: &SolveInput<D>,
    stats: &mut ArapStats,
    progress: &mut Option<&mut dyn FnMut(Progress) -> bool>,
    (energy, objective): (f64, f64),
    rules_from: usize,
) -> Result<bool> {
    stats.energy.push(energy);
    stats.objective.push(objective);
    let reason = if stats.iterations < rules_from {
        StopReason::IterationLimit
    } else {
        stop_rule(stats, input.tolerance, input.objective_tolerance)
    };
    let done = reason != StopReason::IterationLimit || stats.iterations >= input.max_iterations;
    stats.stopped_by = reason;
    if let Some(cb) = progress.as_deref_mut() {
        let p = Progress {
            iteration: stats.iterations,
            energy,
            objective,
            max_change: stats.max_change.last().copied().unwrap_or(f64::INFINITY),
        };
        if !cb(p) {
            return Err(Error::new(
                ErrorKind::Cancelled,
                format!(
                    "cancelled by the progress callback after {} iterations",
                    stats.iterations
                ),
            ));
        }
    }
    Ok(done)
}

/// The plain local/global iteration from the initial guess in `state`.
fn plain<const D: usize>(
    prep: &Prepared,
    input: &SolveInput<D>,
    target: &[[f64; D]],
    state: State<'_, D>,
    buffers: Buffers<'_>,
    stats: &mut ArapStats,
    mut progress: Option<&mut dyn FnMut(Progress) -> bool>,
) -> Result<()> {
    let (x, rot, warm) = state;
    let (rhs, delta) = buffers;
    loop {
        let start = Instant::now();
        let energy = local_step(prep, input.rest, x, input.rotation_smoothness, rot, warm);
        stats.local_seconds += start.elapsed().as_secs_f64();
        let objective = energy + penalty(prep, x, target);
        if record(input, stats, &mut progress, (energy, objective), 0)? {
            return Ok(());
        }
        global_step(prep, input, target, rot, x, rhs, delta, stats)?;
        stats.iterations += 1;
    }
}

/// The Anderson-accelerated iteration (Peng et al. 2018) from the initial
/// guess in `state`, over the solved coordinates of the points: each
/// iteration takes the plain global step `g = G(x)` from the rotations
/// fitted at `x`, extrapolates from the history, fits rotations at the
/// extrapolated point and keeps it only when its penalised objective
/// `E(x, R(x)) + penalty` is below the current one; otherwise it takes `g`
/// and forgets the history. So the objective never increases. Energies
/// and objectives are recorded with the rotations fitted to the points.
fn accelerated<const D: usize>(
    prep: &Prepared,
    input: &SolveInput<D>,
    target: &[[f64; D]],
    state: State<'_, D>,
    buffers: Buffers<'_>,
    stats: &mut ArapStats,
    mut progress: Option<&mut dyn FnMut(Progress) -> bool>,
) -> Result<()> {
    let (x, rot, warm) = state;
    let (rhs, delta) = buffers;
    let solved = input.solved.clone();
    let mut history = Anderson::new(input.anderson);
    let mut energy = fit_and_measure(prep, input, x, rot, warm, stats);
    let mut objective = energy + penalty(prep, x, target);
    loop {
        // The first iteration is a plain step (no history yet): a small
        // plain step says little when the plain iteration crawls, so the
        // rules apply from the first accelerated attempt on.
        let rules_from = MIN_ACCELERATED_ITERATIONS;
        if record(input, stats, &mut progress, (energy, objective), rules_from)? {
            return Ok(());
        }
        let mut g = x.clone();
        global_step(prep, input, target, rot, &mut g, rhs, delta, stats)?;
        let gf = flatten(&g, &solved);
        let f: Vec<f64> = gf
            .par_iter()
            .zip(flatten(x, &solved).par_iter())
            .map(|(a, b)| a - b)
            .collect();
        let mut taken = false;
        if let Some(candidate) = history.step(&gf, &f) {
            let mut xa = x.clone();
            unflatten(&candidate, &solved, &mut xa);
            let (mut ra, mut wa) = (rot.clone(), warm.clone());
            let ea = fit_and_measure(prep, input, &xa, &mut ra, &mut wa, stats);
            let oa = ea + penalty(prep, &xa, target);
            if oa.is_finite() && oa < objective {
                let change = max_spatial_change(x, &xa, &input.spatial);
                *stats.max_change.last_mut().expect("pushed by global_step") = change;
                (*x, *rot, *warm) = (xa, ra, wa);
                (energy, objective) = (ea, oa);
                stats.anderson_accepted += 1;
                taken = true;
            } else {
                stats.anderson_rejected += 1;
                history.reset();
                history.step(&gf, &f);
            }
        }
        if !taken {
            *x = g;
            energy = fit_and_measure(prep, input, x, rot, warm, stats);
            objective = energy + penalty(prep, x, target);
        }
        stats.iterations += 1;
    }
}

/// Fits the rotations to `x` (the local step) and returns the energy with
/// the fitted rotations (SR-ARAP: with their smoothness term).
fn fit_and_measure<const D: usize>(
    prep: &Prepared,
    input: &SolveInput<D>,
    x: &[[f64; D]],
    rot: &mut [Mat<D>],
    warm: &mut [Mat<D>],
    stats: &mut ArapStats,
) -> f64 {
    let start = Instant::now();
    local_step(prep, input.rest, x, input.rotation_smoothness, rot, warm);
    let energy = energy_at(prep, input.rest, x, input.rotation_smoothness, rot);
    stats.local_seconds += start.elapsed().as_secs_f64();
    energy
}

/// The solved coordinates of `x`, coordinate-major: `solved.len() * n`.
fn flatten<const D: usize>(x: &[[f64; D]], solved: &Range<usize>) -> Vec<f64> {
    solved
        .clone()
        .flat_map(|c| x.iter().map(move |p| p[c]))
        .collect()
}

/// Writes `flat` (as from [`flatten`]) into the solved coordinates of `x`.
fn unflatten<const D: usize>(flat: &[f64], solved: &Range<usize>, x: &mut [[f64; D]]) {
    let n = x.len();
    for (k, c) in solved.clone().enumerate() {
        for (p, v) in x.iter_mut().zip(&flat[k * n..(k + 1) * n]) {
            p[c] = *v;
        }
    }
}

/// The largest change of a spatial coordinate from `a` to `b`.
fn max_spatial_change<const D: usize>(
    a: &[[f64; D]],
    b: &[[f64; D]],
    spatial: &Range<usize>,
) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| {
            spatial
                .clone()
                .map(|c| (p[c] - q[c]).abs())
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

/// `E(X', R)`: the ARAP energy of the points with the given rotations, plus
/// the rotation-smoothness term of `R` when there is one.
fn energy_at<const D: usize>(
    prep: &Prepared,
    rest: &[[f64; D]],
    x: &[[f64; D]],
    smoothness: Option<&RotationSmoothness>,
    rot: &[Mat<D>],
) -> f64 {
    let energies: Vec<f64> = (0..x.len())
        .into_par_iter()
        .map(|a| {
            let ra = &rot[a];
            let mut energy = 0.0;
            for (b, w) in prep.graph.edges(a) {
                for c in 0..D {
                    let re: f64 = (0..D).map(|d| ra[c][d] * (rest[a][d] - rest[b][d])).sum();
                    energy += w * ((x[a][c] - x[b][c]) - re).powi(2);
                }
            }
            if let Some(sm) = smoothness {
                energy += sm.energy_at(a, rot);
            }
            energy
        })
        .collect();
    deterministic_sum(&energies)
}

/// `X' <- X' + A^-1 r` on the solved columns, `r` assembled edge by edge
/// from the current rotations. Records the largest spatial change.
#[allow(clippy::too_many_arguments)]
fn global_step<const D: usize>(
    prep: &Prepared,
    input: &SolveInput<D>,
    target: &[[f64; D]],
    rot: &[Mat<D>],
    x: &mut [[f64; D]],
    rhs: &mut [f64],
    delta: &mut [f64],
    stats: &mut ArapStats,
) -> Result<()> {
    let start = Instant::now();
    let n = prep.n();
    let residual: Vec<[f64; D]> = (0..n)
        .into_par_iter()
        .map(|a| residual_at(prep, input.rest, x, rot, target, a))
        .collect();
    let cols = input.solved.clone();
    for (k, c) in cols.clone().enumerate() {
        for (r, res) in rhs[k * n..(k + 1) * n].iter_mut().zip(&residual) {
            *r = res[c];
        }
    }
    prep.factor.solve_into(rhs, delta, cols.len())?;
    let mut change = 0.0f64;
    for (k, c) in cols.enumerate() {
        let spatial = input.spatial.contains(&c);
        for (xa, d) in x.iter_mut().zip(&delta[k * n..(k + 1) * n]) {
            xa[c] += d;
            if spatial {
                change = change.max(d.abs());
            }
        }
    }
    stats.max_change.push(change);
    stats.global_seconds += start.elapsed().as_secs_f64();
    Ok(())
}

/// `r_a = sum_b w_ab [ (R_a + R_b)/2 (X_a - X_b) - (X'_a - X'_b) ] + kappa_a (x_a - X'_a)`.
#[inline]
fn residual_at<const D: usize>(
    prep: &Prepared,
    rest: &[[f64; D]],
    x: &[[f64; D]],
    rot: &[Mat<D>],
    target: &[[f64; D]],
    a: usize,
) -> [f64; D] {
    let mut r = [0.0; D];
    for (b, w) in prep.graph.edges(a) {
        let e: [f64; D] = std::array::from_fn(|c| rest[a][c] - rest[b][c]);
        for (c, rc) in r.iter_mut().enumerate() {
            let mut re = 0.0;
            for (d, ed) in e.iter().enumerate() {
                re += (rot[a][c][d] + rot[b][c][d]) * ed;
            }
            *rc += w * (0.5 * re - (x[a][c] - x[b][c]));
        }
    }
    let k = prep.penalty[a];
    if k > 0.0 {
        for (c, rc) in r.iter_mut().enumerate() {
            *rc += k * (target[a][c] - x[a][c]);
        }
    }
    r
}

/// Fits every rotation to the current points (in parallel, each from its
/// warm start) and returns the energy `E(X', R_old)` of the rotations it
/// replaces (the objective reached by the previous global step), plus the
/// rotation-smoothness term of `R_old` when there is one; the fits then read
/// their neighbours' `R_old` (Jacobi).
fn local_step<const D: usize>(
    prep: &Prepared,
    rest: &[[f64; D]],
    x: &[[f64; D]],
    smoothness: Option<&RotationSmoothness>,
    rot: &mut [Mat<D>],
    warm: &mut [Mat<D>],
) -> f64 {
    let previous: Option<(&RotationSmoothness, Vec<Mat<D>>)> =
        smoothness.map(|sm| (sm, rot.to_vec()));
    let energies: Vec<f64> = rot
        .par_iter_mut()
        .zip(warm.par_iter_mut())
        .enumerate()
        .map(|(a, (ra, wa))| {
            let mut s = [[0.0; D]; D];
            let mut energy = 0.0;
            for (b, w) in prep.graph.edges(a) {
                let e: [f64; D] = std::array::from_fn(|c| rest[a][c] - rest[b][c]);
                let ep: [f64; D] = std::array::from_fn(|c| x[a][c] - x[b][c]);
                for c in 0..D {
                    let re: f64 = (0..D).map(|d| ra[c][d] * e[d]).sum();
                    energy += w * (ep[c] - re).powi(2);
                    for d in 0..D {
                        s[c][d] += w * e[c] * ep[d];
                    }
                }
            }
            if let Some((sm, old)) = &previous {
                energy += sm.energy_at(a, old);
                sm.add_to_covariance(a, old, &mut s);
            }
            *ra = best_rotation(&s, wa);
            energy
        })
        .collect();
    deterministic_sum(&energies)
}

/// The soft-constraint penalty `2 kappa sum |X'_a - x_a|^2`: with it, the
/// global step minimises exactly `E + penalty` (the gradient of `E` is
/// `4 (L X' - b)`), so this sum is what never increases.
fn penalty<const D: usize>(prep: &Prepared, x: &[[f64; D]], target: &[[f64; D]]) -> f64 {
    let terms: Vec<f64> = prep
        .anchors
        .iter()
        .map(|&a| {
            let a = a as usize;
            (0..D)
                .map(|c| (x[a][c] - target[a][c]).powi(2))
                .sum::<f64>()
        })
        .collect();
    2.0 * prep.kappa * deterministic_sum(&terms)
}

/// A sum whose association depends only on the length (fixed chunks).
fn deterministic_sum(x: &[f64]) -> f64 {
    let partial: Vec<f64> = x
        .par_chunks(SUM_CHUNK)
        .map(|c| c.iter().sum::<f64>())
        .collect();
    partial.iter().sum()
}
