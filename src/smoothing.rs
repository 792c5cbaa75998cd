//! Space-time smoothing of a sequence's positions: implicit smoothing with
//! the space-time operator, `(M - t W) X' = M X` for each coordinate (the
//! time coordinate is untouched), `t = strength * l^2` with `l` the input's
//! mean edge length. Several iterations re-assemble the operator on the
//! current result (the curvature-flow variant of implicit fairing), or reuse
//! the first one. Held vertices and frames are the factor's held unknowns;
//! a per-frame restoration can rescale each frame to its input volume
//! (closed meshes) or area (open meshes).
//!
//! The system is factorised as `(1/t) M - W` (the same matrix divided by
//! `t`), once per assembled operator, and solved for the three coordinates
//! together.

use std::sync::Arc;
use std::time::Instant;

use crate::duals::SpatialDual;
use crate::error::{Error, ErrorKind, Result, try_vec};
use crate::factor::{Diagonal, Factor, FactorOptions, FactorProgress, SystemSpec};
use crate::geometry::{self, Vec3};
use crate::operator::{Laplacian, LaplacianOptions, LaplacianProgress};
use crate::sequence::{DegeneratePolicy, MeshSequence, SequenceOptions};

/// What the per-frame restoration keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Restoration {
    /// No restoration (default).
    #[default]
    None,
    /// Rescale each frame's free vertices about the frame's centroid so that
    /// its enclosed volume (closed meshes) or surface area (open meshes)
    /// equals the input frame's.
    VolumeOrArea,
}

/// Options of [`smooth`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothingOptions {
    /// Dimensionless strength `>= 0`: `t = strength * l^2`, `l` the input's
    /// mean edge length (default 1). 0 returns the input unchanged.
    pub strength: f64,
    /// Time scale of the operator's metric (see [`LaplacianOptions::beta`]), default 1.
    pub beta: f64,
    /// Number of implicit steps `>= 1` (default 1).
    pub iterations: usize,
    /// Re-assemble the operator on the current result before each step after
    /// the first (default true); false reuses the first step's factor.
    pub reassemble: bool,
    /// Spatial dual of the operator (default cotangent).
    pub spatial_dual: SpatialDual,
    /// Degenerate triangles in the operator and in the result's validation.
    pub degenerate: DegeneratePolicy,
    /// Per-frame volume or area restoration (default none).
    pub restoration: Restoration,
    /// How to factorise.
    pub factor: FactorOptions,
}

impl Default for SmoothingOptions {
    fn default() -> Self {
        SmoothingOptions {
            strength: 1.0,
            beta: 1.0,
            iterations: 1,
            reassemble: true,
            spatial_dual: SpatialDual::default(),
            degenerate: DegeneratePolicy::default(),
            restoration: Restoration::default(),
            factor: FactorOptions::default(),
        }
    }
}

impl SmoothingOptions {
    /// Checks the parameters (naming the first bad one).
    pub fn validate(&self) -> Result<()> {
        if !(self.strength.is_finite() && self.strength >= 0.0) {
            return Err(Error::invalid_argument(format!(
                "smoothing strength must be finite and >= 0, got {}",
                self.strength
            )));
        }
        if self.iterations == 0 {
            return Err(Error::invalid_argument(
                "smoothing iterations must be >= 1, got 0",
            ));
        }
        self.laplacian_options().validate()
    }

    fn laplacian_options(&self) -> LaplacianOptions {
        LaplacianOptions {
            beta: self.beta,
            spatial_dual: self.spatial_dual,
            degenerate: self.degenerate,
            ..Default::default()
        }
    }
}

/// Vertices and frames kept where they are (indices need not be sorted;
/// repeats are allowed).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Held<'a> {
    /// Vertices held in every frame, each `< V`.
    pub vertices: &'a [u32],
    /// Frames held entirely, each `< K`.
    pub frames: &'a [u32],
}

/// Timings and sizes of one smoothing step (seconds).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SmoothingStep {
    /// Operator assembly (0 when the previous operator was reused).
    pub assembly_seconds: f64,
    /// Ordering, analysis and numeric factorisation (0 when reused).
    pub factor_seconds: f64,
    /// Right-hand side, solve for three coordinates and restoration.
    pub solve_seconds: f64,
}

/// The result of [`smooth`].
#[derive(Debug, Clone)]
pub struct Smoothed {
    /// The smoothed sequence (same connectivity and times), validated.
    pub sequence: MeshSequence,
    /// One entry per step.
    pub steps: Vec<SmoothingStep>,
}

/// Signed enclosed volume of one frame, `sum_f a.(b x c) / 6` (closed,
/// consistently oriented meshes).
pub fn frame_volume(seq: &MeshSequence, positions: &[Vec3]) -> f64 {
    seq.connectivity()
        .triangles()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| positions[v as usize]);
            geometry::dot(a, geometry::cross(b, c))
        })
        .sum::<f64>()
        / 6.0
}

/// Surface area of one frame.
pub fn frame_area(seq: &MeshSequence, positions: &[Vec3]) -> f64 {
    seq.connectivity()
        .triangles()
        .iter()
        .map(|t| geometry::triangle_area(t.map(|v| positions[v as usize])))
        .sum()
}

/// The free unknowns `k*V + i` (none of the held vertices or frames), or an
/// error naming an out-of-range index.
fn free_unknowns(v: usize, k: usize, held: &Held) -> Result<Option<Vec<u32>>> {
    if held.vertices.is_empty() && held.frames.is_empty() {
        return Ok(None);
    }
    let mut vertex_held = vec![false; v];
    for (p, &i) in held.vertices.iter().enumerate() {
        *vertex_held.get_mut(i as usize).ok_or_else(|| {
            Error::new(
                ErrorKind::IndexOutOfRange,
                format!("held vertex {p} is {i}, not below V={v}"),
            )
        })? = true;
    }
    let mut frame_held = vec![false; k];
    for (p, &f) in held.frames.iter().enumerate() {
        *frame_held.get_mut(f as usize).ok_or_else(|| {
            Error::new(
                ErrorKind::IndexOutOfRange,
                format!("held frame {p} is {f}, not below K={k}"),
            )
        })? = true;
    }
    let n_total = crate::error::checked_mul(v, k, "K*V")?;
    if u32::try_from(n_total).is_err() {
        return Err(Error::invalid_argument(format!(
            "K*V = {n_total} unknowns do not fit 32-bit indices"
        )));
    }
    Ok(Some(
        (0..k)
            .filter(|&f| !frame_held[f])
            .flat_map(|f| {
                let vertex_held = &vertex_held;
                (0..v)
                    .filter(move |&i| !vertex_held[i])
                    .map(move |i| (f * v + i) as u32)
            })
            .collect(),
    ))
}

/// One implicit step from `x` (frame-major `K*V` points): the solution of
/// `((1/t) M - W) X' = (1/t) M X` on the free unknowns, `X' = X` on the held.
fn implicit_step(factor: &Factor, mass: &[f64], inv_t: f64, x: &[Vec3]) -> Result<Vec<Vec3>> {
    let n_total = x.len();
    let n = factor.n();
    let mut x_full = try_vec(3 * n_total, 0.0)?;
    for c in 0..3 {
        for (u, p) in x.iter().enumerate() {
            x_full[c * n_total + u] = p[c];
        }
    }
    let free: Vec<usize> = match factor.free() {
        Some(f) => f.iter().map(|&u| u as usize).collect(),
        None => (0..n_total).collect(),
    };
    let mut rhs = try_vec(3 * n, 0.0)?;
    for c in 0..3 {
        for (r, &u) in free.iter().enumerate() {
            rhs[c * n + r] = inv_t * mass[u] * x[u][c];
        }
    }
    factor.held_rhs_correction(&x_full, &mut rhs, 3)?;
    let sol = factor.solve(&rhs, 3)?;
    let mut out = x.to_vec();
    for c in 0..3 {
        for (r, &u) in free.iter().enumerate() {
            out[u][c] = sol[c * n + r];
        }
    }
    Ok(out)
}

/// Rescales the free vertices of frame `p` about their centroid until its
/// volume (closed) or area (open) matches `target` (secant iterations on the
/// scale factor; with nothing held in the frame one step is exact up to
/// rounding). Leaves the frame as it is when the measure is not positive.
fn restore_frame(
    seq: &MeshSequence,
    p: &mut [Vec3],
    free: &[bool],
    closed: bool,
    target: f64,
) -> Result<()> {
    let measure = |q: &[Vec3]| {
        if closed {
            frame_volume(seq, q)
        } else {
            frame_area(seq, q)
        }
    };
    let n_free = free.iter().filter(|&&f| f).count();
    if n_free == 0 || target <= 0.0 {
        return Ok(());
    }
    let mut centre = [0.0; 3];
    for (q, _) in p.iter().zip(free).filter(|(_, f)| **f) {
        centre = geometry::add(centre, *q);
    }
    let centre = geometry::scale(1.0 / n_free as f64, centre);
    let base: Vec<Vec3> = p.to_vec();
    let scaled = |s: f64, out: &mut [Vec3]| {
        for ((o, b), &f) in out.iter_mut().zip(&base).zip(free) {
            if f {
                *o = geometry::add(centre, geometry::scale(s, geometry::sub(*b, centre)));
            }
        }
    };
    let m1 = measure(p);
    if m1 <= 0.0 {
        return Ok(());
    }
    let power = if closed { 3.0 } else { 2.0 };
    // Exact when every vertex is free; the starting guess otherwise.
    let (mut s0, mut f0) = (1.0, m1 - target);
    let mut s1 = (target / m1).powf(1.0 / power);
    let mut work = base.clone();
    for _ in 0..50 {
        scaled(s1, &mut work);
        let f1 = measure(&work) - target;
        if f1.abs() <= 1e-13 * target || f1 == f0 {
            break;
        }
        let next = s1 - f1 * (s1 - s0) / (f1 - f0);
        (s0, f0, s1) = (s1, f1, next);
        if !(s1.is_finite() && s1 > 0.0) {
            return Err(Error::new(
                ErrorKind::InvalidArgument,
                "volume restoration: no positive scale restores the frame's measure",
            ));
        }
    }
    scaled(s1, p);
    Ok(())
}

/// What a smoothing reports to its progress callback
/// ([`smooth_with_progress`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SmoothingProgress {
    /// Implicit steps finished.
    pub steps_done: usize,
    /// Implicit steps asked for (`iterations`; 0 when the strength is 0 and
    /// nothing is done).
    pub steps_total: usize,
    /// What runs: between steps, or inside step `steps_done` (counting from
    /// 0) its operator assembly or its factorisation.
    pub stage: SmoothingStage,
}

/// The stage a [`SmoothingProgress`] reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SmoothingStage {
    /// Between steps: before the first and after each.
    Steps,
    /// The step's assembly of the operator on the current result (each of
    /// [`Laplacian::new_with_progress`]'s reports).
    Operator(LaplacianProgress),
    /// The step's factorisation of `M - t W` (each of
    /// [`Factor::new_with_progress`]'s reports).
    Factor(FactorProgress),
}

/// Smooths `seq` (see the module docs). `t = strength * l^2`, `l` =
/// [`MeshSequence::mean_edge_length`] of `seq`.
///
/// Errors: bad options or held indices (naming them); an operator or
/// factorisation error of a step; the result failing validation under
/// [`DegeneratePolicy::Fail`] (naming the triangle and frame). Nothing is
/// changed on error.
pub fn smooth(seq: &Arc<MeshSequence>, opts: &SmoothingOptions, held: &Held) -> Result<Smoothed> {
    smooth_with_progress(seq, opts, held, &mut |_| true)
}

/// [`smooth`], calling `progress` sequentially on the calling thread: with
/// [`SmoothingStage::Steps`] before the first step (`steps_done = 0`) and
/// after each, and inside every step that assembles and factorises (the
/// first, or every one with `reassemble`) with the assembly's and the
/// factorisation's own reports. Returning false stops with
/// [`ErrorKind::Cancelled`](crate::error::ErrorKind::Cancelled), the message
/// naming the step and stage, and nothing is returned. The strength-0 copy
/// calls it once, with `steps_total = 0`. The result does not depend on
/// whether or how progress is reported.
pub fn smooth_with_progress(
    seq: &Arc<MeshSequence>,
    opts: &SmoothingOptions,
    held: &Held,
    progress: &mut dyn FnMut(SmoothingProgress) -> bool,
) -> Result<Smoothed> {
    opts.validate()?;
    let (v, k) = (seq.n_vertices(), seq.n_frames());
    let free = free_unknowns(v, k, held)?;
    let seq_options = SequenceOptions {
        degenerate: opts.degenerate,
    };
    let cancelled = |done: usize| {
        Error::new(
            ErrorKind::Cancelled,
            format!(
                "smoothing cancelled by the progress callback after step {done} of {}",
                opts.iterations
            ),
        )
    };
    let between = |steps_done, steps_total| SmoothingProgress {
        steps_done,
        steps_total,
        stage: SmoothingStage::Steps,
    };
    // An error of a step's assembly or factorisation, its cancel named.
    let in_step = |step: usize, e: Error| {
        e.cancelled_in(format_args!(
            "smoothing step {} of {}",
            step + 1,
            opts.iterations
        ))
    };
    if opts.strength == 0.0 {
        if !progress(between(0, 0)) {
            return Err(cancelled(0));
        }
        return Ok(Smoothed {
            sequence: (**seq).clone(),
            steps: Vec::new(),
        });
    }
    let l = seq.mean_edge_length();
    let inv_t = 1.0 / (opts.strength * l * l);
    let closed = seq.connectivity().n_boundary_edges() == 0;
    let targets: Vec<f64> = (0..k)
        .map(|f| {
            if closed {
                frame_volume(seq, seq.frame(f))
            } else {
                frame_area(seq, seq.frame(f))
            }
        })
        .collect();
    let free_mask: Vec<bool> = match &free {
        None => vec![true; v * k],
        Some(f) => {
            let mut m = vec![false; v * k];
            for &u in f {
                m[u as usize] = true;
            }
            m
        }
    };
    let lap_opts = opts.laplacian_options();
    let mut current = Arc::clone(seq);
    let mut x: Vec<Vec3> = seq.positions().to_vec();
    let mut steps = Vec::with_capacity(opts.iterations);
    let mut system: Option<(Factor, Vec<f64>)> = None;
    if !progress(between(0, opts.iterations)) {
        return Err(cancelled(0));
    }
    for step in 0..opts.iterations {
        let mut stats = SmoothingStep::default();
        if system.is_none() || opts.reassemble {
            let start = Instant::now();
            if step > 0 {
                current = Arc::new(seq.with_positions(x.clone(), seq_options)?);
            }
            let in_stage = |stage| SmoothingProgress {
                steps_done: step,
                steps_total: opts.iterations,
                stage,
            };
            let lap = Laplacian::new_with_progress(current.clone(), &lap_opts, &mut |p| {
                progress(in_stage(SmoothingStage::Operator(p)))
            })
            .map_err(|e| in_step(step, e))?;
            stats.assembly_seconds = start.elapsed().as_secs_f64();
            let start = Instant::now();
            let factor = Factor::new_with_progress(
                &SystemSpec {
                    stiffness: lap.stiffness(),
                    mass: lap.mass(),
                    alpha: inv_t,
                    diagonal: Diagonal::None,
                    free: free.as_deref(),
                    n_vertices: Some(v),
                },
                &opts.factor,
                &mut |p| progress(in_stage(SmoothingStage::Factor(p))),
            )
            .map_err(|e| in_step(step, e))?;
            stats.factor_seconds = start.elapsed().as_secs_f64();
            system = Some((factor, lap.mass().to_vec()));
        }
        let start = Instant::now();
        let (factor, mass) = system.as_ref().expect("assembled above");
        x = implicit_step(factor, mass, inv_t, &x)?;
        if opts.restoration == Restoration::VolumeOrArea {
            for f in 0..k {
                restore_frame(
                    seq,
                    &mut x[f * v..(f + 1) * v],
                    &free_mask[f * v..(f + 1) * v],
                    closed,
                    targets[f],
                )?;
            }
        }
        stats.solve_seconds = start.elapsed().as_secs_f64();
        steps.push(stats);
        if !progress(between(step + 1, opts.iterations)) {
            return Err(cancelled(step + 1));
        }
    }
    let sequence = seq.with_positions(x, seq_options)?;
    Ok(Smoothed { sequence, steps })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::noise::{Noise, NoiseModel};
    use crate::synthetic::BarShape;

    fn bar() -> Arc<MeshSequence> {
        let shape = BarShape {
            n_around: 12,
            n_along: 12,
            ..Default::default()
        };
        Arc::new(shape.bending_sequence(6, 1.2).unwrap())
    }

    fn rms(a: &[Vec3], b: &[Vec3]) -> f64 {
        let s: f64 = a
            .iter()
            .zip(b)
            .map(|(p, q)| {
                let d = geometry::sub(*p, *q);
                geometry::dot(d, d)
            })
            .sum();
        (s / a.len() as f64).sqrt()
    }

    #[test]
    fn progress_counts_the_steps_and_cancel_stops_at_once() {
        let seq = bar();
        let opts = SmoothingOptions {
            strength: 0.1,
            iterations: 3,
            ..Default::default()
        };
        let mut seen = Vec::new();
        let out = smooth_with_progress(&seq, &opts, &Held::default(), &mut |p| {
            seen.push(p);
            true
        })
        .unwrap();
        let between: Vec<_> = seen
            .iter()
            .filter(|p| p.stage == SmoothingStage::Steps)
            .map(|p| (p.steps_done, p.steps_total))
            .collect();
        assert_eq!(between, [(0, 3), (1, 3), (2, 3), (3, 3)]);
        let plain = smooth(&seq, &opts, &Held::default()).unwrap();
        assert_eq!(out.sequence.positions(), plain.sequence.positions());
        for stop_at in [0, 2] {
            let mut calls = 0;
            let e = smooth_with_progress(&seq, &opts, &Held::default(), &mut |p| {
                calls += 1;
                p.stage != SmoothingStage::Steps || p.steps_done < stop_at
            })
            .unwrap_err();
            assert_eq!(e.kind(), ErrorKind::Cancelled);
            assert!(
                e.to_string()
                    .contains(&format!("after step {stop_at} of 3")),
                "{e}"
            );
            let at = seen
                .iter()
                .position(|p| p.stage == SmoothingStage::Steps && p.steps_done == stop_at)
                .unwrap();
            assert_eq!(calls, at + 1);
        }
    }

    #[test]
    fn every_step_that_assembles_reports_its_operator_and_factorisation_and_can_cancel_there() {
        let seq = bar();
        for reassemble in [false, true] {
            let opts = SmoothingOptions {
                strength: 0.1,
                iterations: 3,
                reassemble,
                ..Default::default()
            };
            let mut seen = Vec::new();
            let out = smooth_with_progress(&seq, &opts, &Held::default(), &mut |p| {
                seen.push(p);
                true
            })
            .unwrap();
            assert_eq!(
                out.sequence.positions(),
                smooth(&seq, &opts, &Held::default())
                    .unwrap()
                    .sequence
                    .positions()
            );
            for step in 0..3 {
                let inside = |p: &&SmoothingProgress| {
                    p.steps_done == step && p.stage != SmoothingStage::Steps
                };
                let operator = seen
                    .iter()
                    .filter(inside)
                    .filter(|p| matches!(p.stage, SmoothingStage::Operator(_)))
                    .count();
                let factor = seen
                    .iter()
                    .filter(inside)
                    .filter(|p| matches!(p.stage, SmoothingStage::Factor(_)))
                    .count();
                let assembles = reassemble || step == 0;
                assert_eq!(operator > 0 && factor > 0, assembles, "step {step}");
                assert_eq!(operator + factor == 0, !assembles, "step {step}");
            }
            // Cancel at every report inside the steps: the error names the
            // step and the stage, and nothing is returned.
            for (i, p) in seen.iter().enumerate() {
                if p.stage == SmoothingStage::Steps {
                    continue;
                }
                let mut calls = 0;
                let e = smooth_with_progress(&seq, &opts, &Held::default(), &mut |_| {
                    calls += 1;
                    calls <= i
                })
                .unwrap_err();
                assert_eq!(e.kind(), ErrorKind::Cancelled);
                let msg = e.to_string();
                assert!(
                    msg.contains(&format!("smoothing step {} of 3", p.steps_done + 1)),
                    "{msg}"
                );
                let stage = match p.stage {
                    SmoothingStage::Operator(_) => "operator assembly cancelled",
                    SmoothingStage::Factor(_) => "factorisation cancelled",
                    SmoothingStage::Steps => unreachable!(),
                };
                assert!(msg.contains(stage), "{msg}");
                assert_eq!(calls, i + 1);
            }
        }
    }

    #[test]
    fn smoothing_reduces_noise() {
        let clean = Arc::new(
            BarShape {
                n_around: 24,
                n_along: 40,
                ..Default::default()
            }
            .bending_sequence(6, 1.2)
            .unwrap(),
        );
        let noisy = Arc::new(
            Noise {
                model: NoiseModel::Isotropic,
                level: 0.3,
                seed: 11,
            }
            .apply(&clean, SequenceOptions::default())
            .unwrap(),
        );
        let before = rms(noisy.positions(), clean.positions());
        // One strong step, or three weaker ones on re-assembled operators
        // (measured: 0.80 and 0.81 of the noisy RMS).
        for (strength, iterations) in [(0.2, 1), (0.1, 3)] {
            let opts = SmoothingOptions {
                strength,
                iterations,
                restoration: Restoration::VolumeOrArea,
                ..Default::default()
            };
            let out = smooth(&noisy, &opts, &Held::default()).unwrap();
            let after = rms(out.sequence.positions(), clean.positions());
            assert_eq!(out.steps.len(), iterations);
            assert!(after < 0.85 * before, "{iterations}: {after} vs {before}");
        }
    }

    #[test]
    fn strength_zero_is_the_identity_and_options_are_checked() {
        let seq = bar();
        let opts = SmoothingOptions {
            strength: 0.0,
            ..Default::default()
        };
        let out = smooth(&seq, &opts, &Held::default()).unwrap();
        assert_eq!(out.sequence.positions(), seq.positions());
        for bad in [
            SmoothingOptions {
                strength: -1.0,
                ..Default::default()
            },
            SmoothingOptions {
                iterations: 0,
                ..Default::default()
            },
            SmoothingOptions {
                beta: 0.0,
                ..Default::default()
            },
        ] {
            assert!(smooth(&seq, &bad, &Held::default()).is_err());
        }
        let held = Held {
            vertices: &[u32::MAX],
            frames: &[],
        };
        let e = smooth(&seq, &SmoothingOptions::default(), &held).unwrap_err();
        assert!(e.message().contains("held vertex 0"), "{}", e.message());
    }

    #[test]
    fn held_vertices_and_frames_do_not_move() {
        let seq = bar();
        let (v, k) = (seq.n_vertices(), seq.n_frames());
        let held = Held {
            vertices: &[0, 5, 17],
            frames: &[2],
        };
        let opts = SmoothingOptions {
            strength: 0.5,
            iterations: 2,
            ..Default::default()
        };
        let out = smooth(&seq, &opts, &held).unwrap();
        let (a, b) = (seq.positions(), out.sequence.positions());
        for f in 0..k {
            for i in 0..v {
                let u = f * v + i;
                if f == 2 || [0, 5, 17].contains(&i) {
                    assert_eq!(a[u], b[u], "held ({f}, {i}) moved");
                }
            }
        }
        assert!(rms(a, b) > 0.0);
    }

    #[test]
    fn restoration_restores_each_frames_volume() {
        let seq = bar();
        for held in [
            Held::default(),
            Held {
                vertices: &[3, 40],
                frames: &[],
            },
        ] {
            let opts = SmoothingOptions {
                strength: 2.0,
                restoration: Restoration::VolumeOrArea,
                ..Default::default()
            };
            let plain = smooth(
                &seq,
                &SmoothingOptions {
                    restoration: Restoration::None,
                    ..opts
                },
                &held,
            )
            .unwrap();
            let restored = smooth(&seq, &opts, &held).unwrap();
            for f in 0..seq.n_frames() {
                let want = frame_volume(&seq, seq.frame(f));
                let shrunk = frame_volume(&seq, plain.sequence.frame(f));
                let got = frame_volume(&seq, restored.sequence.frame(f));
                // Smoothing shrinks; restoration gives the volume back.
                assert!(shrunk < (1.0 - 1e-3) * want, "{shrunk} vs {want}");
                assert!(((got - want) / want).abs() < 1e-12, "{got} vs {want}");
            }
        }
    }
}
