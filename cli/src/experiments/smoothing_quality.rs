//! The smoothing quality benchmark: clean sequences, corrupted by a noise
//! model, smoothed by space-time smoothing ([`meshseq::smooth`]) and by three
//! baselines, each method at the parameters of its grid that bring it
//! closest to the clean sequence. The error is the RMS distance of the
//! result's vertices from the clean ones over all frames, in mean edge
//! lengths of the clean sequence ([`rms_error`]).
//!
//! The baselines:
//!
//! * per-frame implicit fairing as libigl's tutorial does it
//!   ([`per_frame_fairing`]): per frame `(M - t L) X' = M X`, `L` the
//!   cotangent Laplacian of the input frame (unclamped cotangents, kept over
//!   the steps), `M` the barycentric mass recomputed on the current result
//!   before each step, `t = strength * l^2` with `l` the input's mean edge
//!   length;
//! * a temporal Gaussian filter of each vertex's trajectory
//!   ([`temporal_gaussian`]);
//! * per-frame fairing followed by the temporal filter.
//!
//! Space-time smoothing is run one step at a time ([`space_time_steps`]), the
//! operator re-assembled on the current result before each step, so that a
//! grid over the number of steps costs no more than its longest run.

use std::sync::Arc;
use std::time::Instant;

use meshseq::geometry::{self, Vec3};
use meshseq::{
    CsrMatrix, Diagonal, Factor, FactorOptions, Held, MeshSequence, Noise, NoiseModel, NoiseRng,
    Result, SequenceOptions, SmoothingOptions, SparsityPattern, SystemSpec, smooth,
};

/// How the clean sequence is corrupted; levels in mean edge lengths of the
/// clean sequence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Corruption {
    /// I.i.d. Gaussian offsets per vertex, frame and coordinate of this
    /// standard deviation ([`NoiseModel::Isotropic`]).
    Iid(f64),
    /// One Gaussian offset per vertex and frame along the vertex normal
    /// ([`NoiseModel::AlongNormals`]).
    AlongNormals(f64),
    /// Every frame moved rigidly ([`rigid_jitter`]).
    RigidJitter(f64),
}

impl Corruption {
    /// A short name for tables ("iid 0.3", "normals 0.3", "rigid 0.3").
    pub fn label(&self) -> String {
        match self {
            Corruption::Iid(l) => format!("iid {l}"),
            Corruption::AlongNormals(l) => format!("normals {l}"),
            Corruption::RigidJitter(l) => format!("rigid {l}"),
        }
    }

    /// The corrupted copy of `clean` (seeded, reproducible).
    pub fn apply(&self, clean: &MeshSequence, seed: u64) -> Result<MeshSequence> {
        let options = SequenceOptions::default();
        match *self {
            Corruption::Iid(level) => Noise {
                model: NoiseModel::Isotropic,
                level,
                seed,
            }
            .apply(clean, options),
            Corruption::AlongNormals(level) => Noise {
                model: NoiseModel::AlongNormals,
                level,
                seed,
            }
            .apply(clean, options),
            Corruption::RigidJitter(level) => {
                clean.with_positions(rigid_jitter(clean, level, seed), options)
            }
        }
    }
}

/// Per-frame rigid jitter: each frame rotated about its centroid, about a
/// random axis by an angle of standard deviation `level * l / r` (`r` the
/// frame's RMS distance of the vertices from the centroid, so that the
/// rotation moves the vertices by about `level * l`), then translated by a
/// Gaussian vector of standard deviation `level * l` per coordinate; `l` the
/// mean edge length of `seq`. Frame-major `K*V` positions.
pub fn rigid_jitter(seq: &MeshSequence, level: f64, seed: u64) -> Vec<Vec3> {
    let l = seq.mean_edge_length();
    let v = seq.n_vertices();
    let mut rng = NoiseRng::new(seed);
    let mut out = Vec::with_capacity(seq.positions().len());
    for k in 0..seq.n_frames() {
        let p = seq.frame(k);
        let centre = geometry::scale(
            1.0 / v as f64,
            p.iter().fold([0.0; 3], |a, &q| geometry::add(a, q)),
        );
        let r = (p
            .iter()
            .map(|&q| geometry::dot(geometry::sub(q, centre), geometry::sub(q, centre)))
            .sum::<f64>()
            / v as f64)
            .sqrt();
        let axis = loop {
            let a = [rng.gaussian(), rng.gaussian(), rng.gaussian()];
            let n = geometry::norm(a);
            if n > 1e-12 {
                break geometry::scale(1.0 / n, a);
            }
        };
        let angle = if r > 0.0 {
            level * l / r * rng.gaussian()
        } else {
            0.0
        };
        let shift = [0, 1, 2].map(|_| level * l * rng.gaussian());
        let (s, c) = angle.sin_cos();
        for &q in p {
            // Rodrigues' rotation of q - centre about the unit axis.
            let d = geometry::sub(q, centre);
            let rotated = geometry::add(
                geometry::add(
                    geometry::scale(c, d),
                    geometry::scale(s, geometry::cross(axis, d)),
                ),
                geometry::scale((1.0 - c) * geometry::dot(axis, d), axis),
            );
            out.push(geometry::add(geometry::add(centre, rotated), shift));
        }
    }
    out
}

/// RMS distance of `x` from the clean positions (frame-major `K*V`), in mean
/// edge lengths of `clean`.
pub fn rms_error(clean: &MeshSequence, x: &[Vec3]) -> f64 {
    let sum: f64 = clean
        .positions()
        .iter()
        .zip(x)
        .map(|(&a, &b)| {
            let d = geometry::sub(a, b);
            geometry::dot(d, d)
        })
        .sum();
    (sum / x.len() as f64).sqrt() / clean.mean_edge_length()
}

/// The mesh's `V x V` pattern: each vertex's row holds itself and its
/// neighbours, sorted.
fn vertex_pattern(seq: &MeshSequence) -> Result<Arc<SparsityPattern>> {
    let v = seq.n_vertices();
    let mut rows: Vec<Vec<u32>> = (0..v as u32).map(|i| vec![i]).collect();
    for &[i, j] in seq.connectivity().edges() {
        rows[i as usize].push(j);
        rows[j as usize].push(i);
    }
    let mut indptr = Vec::with_capacity(v + 1);
    let mut indices = Vec::new();
    indptr.push(0);
    for mut row in rows {
        row.sort_unstable();
        indices.extend(row);
        indptr.push(indices.len());
    }
    Ok(Arc::new(SparsityPattern::new(v, indptr, indices)?))
}

/// The cotangent Laplacian of one frame as libigl's `cotmatrix` builds it
/// (negative semi-definite): off the diagonal `(cot a + cot b) / 2` for each
/// edge, `a` and `b` the angles opposite it (not clamped), the diagonal
/// minus the row sum.
pub fn cotangent_laplacian(
    seq: &MeshSequence,
    pattern: &Arc<SparsityPattern>,
    positions: &[Vec3],
) -> Result<CsrMatrix> {
    let mut values = vec![0.0; pattern.nnz()];
    let add = |values: &mut [f64], i: u32, j: u32, w: f64| {
        let pos = pattern
            .position(i as usize, j as usize)
            .expect("edge in the pattern");
        values[pos] += w;
    };
    for tri in seq.connectivity().triangles() {
        let p = tri.map(|v| positions[v as usize]);
        for c in 0..3 {
            let u = geometry::sub(p[(c + 1) % 3], p[c]);
            let w = geometry::sub(p[(c + 2) % 3], p[c]);
            let cot = geometry::dot(u, w) / geometry::norm(geometry::cross(u, w));
            let (i, j) = (tri[(c + 1) % 3], tri[(c + 2) % 3]);
            add(&mut values, i, j, 0.5 * cot);
            add(&mut values, j, i, 0.5 * cot);
            add(&mut values, i, i, -0.5 * cot);
            add(&mut values, j, j, -0.5 * cot);
        }
    }
    CsrMatrix::new(Arc::clone(pattern), values)
}

/// Barycentric mass of one frame: a third of the area of each triangle to
/// each of its vertices.
pub fn barycentric_mass(seq: &MeshSequence, positions: &[Vec3]) -> Vec<f64> {
    let mut m = vec![0.0; seq.n_vertices()];
    for tri in seq.connectivity().triangles() {
        let a = geometry::triangle_area(tri.map(|v| positions[v as usize]));
        for &v in tri {
            m[v as usize] += a / 3.0;
        }
    }
    m
}

/// `steps` steps of per-frame implicit fairing of `seq` (see the module
/// docs): the positions after each step, and the seconds of each step (all
/// frames: mass, factorisation and solve; the Laplacians are built before the
/// first step and their time is added to it).
pub fn per_frame_fairing(
    seq: &MeshSequence,
    strength: f64,
    steps: usize,
) -> Result<(Vec<Vec<Vec3>>, Vec<f64>)> {
    let (v, k) = (seq.n_vertices(), seq.n_frames());
    let l = seq.mean_edge_length();
    let inv_t = 1.0 / (strength * l * l);
    let start = Instant::now();
    let pattern = vertex_pattern(seq)?;
    let laplacians = (0..k)
        .map(|f| cotangent_laplacian(seq, &pattern, seq.frame(f)))
        .collect::<Result<Vec<_>>>()?;
    let mut setup = start.elapsed().as_secs_f64();
    let mut x = seq.positions().to_vec();
    let mut results = Vec::with_capacity(steps);
    let mut seconds = Vec::with_capacity(steps);
    for _ in 0..steps {
        let start = Instant::now();
        let mut next = x.clone();
        for (f, lap) in laplacians.iter().enumerate() {
            let frame = &x[f * v..(f + 1) * v];
            let mass = barycentric_mass(seq, frame);
            let factor = Factor::new(
                &SystemSpec {
                    stiffness: lap,
                    mass: &mass,
                    alpha: inv_t,
                    diagonal: Diagonal::None,
                    free: None,
                    n_vertices: None,
                },
                &FactorOptions::default(),
            )?;
            let mut rhs = vec![0.0; 3 * v];
            for c in 0..3 {
                for (i, p) in frame.iter().enumerate() {
                    rhs[c * v + i] = inv_t * mass[i] * p[c];
                }
            }
            let sol = factor.solve(&rhs, 3)?;
            for (i, q) in next[f * v..(f + 1) * v].iter_mut().enumerate() {
                *q = [sol[i], sol[v + i], sol[2 * v + i]];
            }
        }
        x = next;
        seconds.push(start.elapsed().as_secs_f64() + setup);
        setup = 0.0;
        results.push(x.clone());
    }
    Ok((results, seconds))
}

/// Each vertex's trajectory convolved over the frames with a Gaussian of
/// `sigma` frames, truncated at `3 sigma` and renormalised where it is cut
/// by the ends of the sequence. `x`: frame-major `K*V` points.
pub fn temporal_gaussian(x: &[Vec3], n_vertices: usize, sigma: f64) -> Vec<Vec3> {
    let k = x.len() / n_vertices;
    let radius = (3.0 * sigma).floor() as isize;
    let kernel: Vec<f64> = (-radius..=radius)
        .map(|d| (-((d * d) as f64) / (2.0 * sigma * sigma)).exp())
        .collect();
    let mut out = vec![[0.0; 3]; x.len()];
    for f in 0..k as isize {
        let (mut weight, lo, hi) = (0.0, (f - radius).max(0), (f + radius).min(k as isize - 1));
        for g in lo..=hi {
            weight += kernel[(g - f + radius) as usize];
        }
        let row = &mut out[f as usize * n_vertices..(f as usize + 1) * n_vertices];
        for g in lo..=hi {
            let w = kernel[(g - f + radius) as usize] / weight;
            let src = &x[g as usize * n_vertices..(g as usize + 1) * n_vertices];
            for (o, &p) in row.iter_mut().zip(src) {
                *o = geometry::add(*o, geometry::scale(w, p));
            }
        }
    }
    out
}

/// `beta` of a dimensionless `relative` beta on `seq`: `relative (l / dt)^2`
/// (as [`meshseq::LaplacianOptions::beta_relative`] resolves it).
pub fn relative_beta(seq: &MeshSequence, relative: f64) -> f64 {
    let ratio = seq.mean_edge_length() / seq.mean_frame_interval();
    relative * ratio * ratio
}

/// `steps` steps of space-time smoothing of `seq` at `strength` and `beta`,
/// the operator re-assembled on the current result before each: the same as
/// one [`smooth`] call with `iterations = steps` (the strength of each later
/// call is rescaled so that `t` stays that of the input's mean edge length),
/// keeping every step's result. Returns the positions after each step and
/// the seconds of each step (assembly, factorisation and solve). A step that
/// fails (for example an operator whose quadrature does not converge on a
/// nearly collapsing triangle of the current result) ends the run: the
/// results of the steps before it are returned with its error.
pub fn space_time_steps(
    seq: &Arc<MeshSequence>,
    strength: f64,
    beta: f64,
    steps: usize,
) -> (Vec<Vec<Vec3>>, Vec<f64>, Option<meshseq::Error>) {
    let l0 = seq.mean_edge_length();
    let mut current = Arc::clone(seq);
    let mut results = Vec::with_capacity(steps);
    let mut seconds = Vec::with_capacity(steps);
    for _ in 0..steps {
        let l = current.mean_edge_length();
        let opts = SmoothingOptions {
            strength: strength * (l0 / l) * (l0 / l),
            beta,
            iterations: 1,
            ..SmoothingOptions::default()
        };
        let out = match smooth(&current, &opts, &Held::default()) {
            Ok(out) => out,
            Err(e) => return (results, seconds, Some(e)),
        };
        let s = out.steps[0];
        seconds.push(s.assembly_seconds + s.factor_seconds + s.solve_seconds);
        results.push(out.sequence.positions().to_vec());
        current = Arc::new(out.sequence);
    }
    (results, seconds, None)
}

/// One method's best grid point.
#[derive(Debug, Clone, PartialEq)]
pub struct Best {
    /// RMS error in mean edge lengths of the clean sequence.
    pub rms: f64,
    /// The parameters, as printed in the table.
    pub parameters: String,
}

impl Best {
    fn none() -> Self {
        Best {
            rms: f64::INFINITY,
            parameters: String::new(),
        }
    }

    fn offer(&mut self, rms: f64, parameters: impl FnOnce() -> String) {
        if rms < self.rms {
            self.rms = rms;
            self.parameters = parameters();
        }
    }
}

/// The grids searched.
#[derive(Debug, Clone, PartialEq)]
pub struct Grids {
    /// Space-time strengths.
    pub space_time_strengths: Vec<f64>,
    /// Space-time relative betas ([`relative_beta`]).
    pub relative_betas: Vec<f64>,
    /// Largest number of steps of both implicit methods (1..=steps searched).
    pub steps: usize,
    /// Per-frame fairing strengths.
    pub fairing_strengths: Vec<f64>,
    /// Temporal Gaussian sigmas in frames.
    pub sigmas: Vec<f64>,
}

/// The results of one sequence and corruption.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// RMS error of the corrupted input.
    pub noisy: f64,
    /// Per-frame fairing.
    pub fairing: Best,
    /// Temporal Gaussian.
    pub temporal: Best,
    /// Per-frame fairing then the temporal Gaussian.
    pub cascade: Best,
    /// Space-time smoothing.
    pub space_time: Best,
    /// Every space-time grid point: (strength, relative beta, steps, RMS).
    pub space_time_grid: Vec<(f64, f64, usize, f64)>,
    /// Space-time grid points whose run stopped at a failing step (the
    /// steps before it are in the grid), with the error.
    pub space_time_failures: Vec<String>,
    /// Seconds of every space-time step.
    pub space_time_step_seconds: Vec<f64>,
    /// Seconds of every per-frame fairing step (all frames).
    pub fairing_step_seconds: Vec<f64>,
}

impl CaseResult {
    /// The best of the three baselines.
    pub fn best_baseline(&self) -> &Best {
        [&self.fairing, &self.temporal, &self.cascade]
            .into_iter()
            .min_by(|a, b| a.rms.total_cmp(&b.rms))
            .expect("three baselines")
    }
}

/// Runs every method over its grid on `noisy`, errors against `clean`;
/// `progress` is told each space-time grid point as it finishes.
pub fn run_case(
    clean: &MeshSequence,
    noisy: &Arc<MeshSequence>,
    grids: &Grids,
    progress: &mut dyn FnMut(&str),
) -> Result<CaseResult> {
    let v = clean.n_vertices();
    let mut fairing = Best::none();
    let mut temporal = Best::none();
    let mut cascade = Best::none();
    let mut space_time = Best::none();
    let mut fairing_step_seconds = Vec::new();
    for &sigma in &grids.sigmas {
        let rms = rms_error(clean, &temporal_gaussian(noisy.positions(), v, sigma));
        temporal.offer(rms, || format!("sigma {sigma}"));
    }
    for &s in &grids.fairing_strengths {
        let (results, seconds) = per_frame_fairing(noisy, s, grids.steps)?;
        fairing_step_seconds.extend(seconds);
        for (n, x) in results.iter().enumerate() {
            fairing.offer(rms_error(clean, x), || format!("s {s}, {} step(s)", n + 1));
            for &sigma in &grids.sigmas {
                let rms = rms_error(clean, &temporal_gaussian(x, v, sigma));
                cascade.offer(rms, || format!("s {s}, {} step(s), sigma {sigma}", n + 1));
            }
        }
    }
    progress(&format!(
        "baselines: fairing {:.4} ({}), temporal {:.4} ({}), cascade {:.4} ({})",
        fairing.rms,
        fairing.parameters,
        temporal.rms,
        temporal.parameters,
        cascade.rms,
        cascade.parameters
    ));
    let mut grid = Vec::new();
    let mut space_time_step_seconds = Vec::new();
    let mut failures = Vec::new();
    for &r in &grids.relative_betas {
        let beta = relative_beta(noisy, r);
        for &s in &grids.space_time_strengths {
            let (results, seconds, error) = space_time_steps(noisy, s, beta, grids.steps);
            if let Some(e) = &error {
                progress(&format!(
                    "space-time s {s}, beta_rel {r}: step {} failed: {e}",
                    results.len() + 1
                ));
                failures.push(format!(
                    "s {s}, beta_rel {r}, step {}: {e}",
                    results.len() + 1
                ));
            }
            space_time_step_seconds.extend(seconds);
            let errors: Vec<f64> = results.iter().map(|x| rms_error(clean, x)).collect();
            for (n, &rms) in errors.iter().enumerate() {
                grid.push((s, r, n + 1, rms));
                space_time.offer(rms, || format!("s {s}, beta_rel {r}, {} step(s)", n + 1));
            }
            progress(&format!(
                "space-time s {s}, beta_rel {r}: {}",
                errors
                    .iter()
                    .map(|e| format!("{e:.4}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            ));
        }
    }
    Ok(CaseResult {
        noisy: rms_error(clean, noisy.positions()),
        fairing,
        temporal,
        cascade,
        space_time,
        space_time_grid: grid,
        space_time_failures: failures,
        space_time_step_seconds,
        fairing_step_seconds,
    })
}

/// The median of `x` (NaN when empty).
pub fn median(x: &[f64]) -> f64 {
    if x.is_empty() {
        return f64::NAN;
    }
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use meshseq::BarShape;

    fn bar() -> Arc<MeshSequence> {
        let shape = BarShape {
            n_around: 8,
            n_along: 6,
            ..BarShape::default()
        };
        Arc::new(shape.bending_sequence(5, 1.0).unwrap())
    }

    #[test]
    fn chained_steps_equal_one_smooth_call() {
        let seq = bar();
        let noisy = Arc::new(Corruption::Iid(0.2).apply(&seq, 3).unwrap());
        let (steps, _, error) = space_time_steps(&noisy, 0.7, 2.0, 2);
        assert!(error.is_none());
        let opts = SmoothingOptions {
            strength: 0.7,
            beta: 2.0,
            iterations: 2,
            ..SmoothingOptions::default()
        };
        let once = smooth(&noisy, &opts, &Held::default()).unwrap();
        let dev = once
            .sequence
            .positions()
            .iter()
            .zip(&steps[1])
            .map(|(&a, &b)| geometry::norm(geometry::sub(a, b)))
            .fold(0.0, f64::max);
        assert!(dev < 1e-12, "deviation {dev}");
        // The first step alone is different.
        let first = steps[0]
            .iter()
            .zip(&steps[1])
            .map(|(&a, &b)| geometry::norm(geometry::sub(a, b)))
            .fold(0.0, f64::max);
        assert!(first > 1e-6);
    }

    #[test]
    fn rigid_jitter_keeps_edge_lengths_and_moves_frames() {
        let seq = bar();
        let jittered = rigid_jitter(&seq, 0.3, 5);
        let v = seq.n_vertices();
        for k in 0..seq.n_frames() {
            let (p, q) = (seq.frame(k), &jittered[k * v..(k + 1) * v]);
            for &[i, j] in seq.connectivity().edges() {
                let (i, j) = (i as usize, j as usize);
                let a = geometry::norm(geometry::sub(p[i], p[j]));
                let b = geometry::norm(geometry::sub(q[i], q[j]));
                assert!((a - b).abs() < 1e-12 * a.max(1.0));
            }
        }
        let rms = rms_error(&seq, &jittered);
        assert!(rms > 0.1 && rms < 2.0, "rms {rms}");
    }

    #[test]
    fn temporal_gaussian_keeps_linear_motion_inside_and_constants_everywhere() {
        let v = 2;
        let x: Vec<Vec3> = (0..9)
            .flat_map(|k| [[k as f64, 1.0, 0.0], [2.0 * k as f64, -1.0, 3.0]])
            .collect();
        let y = temporal_gaussian(&x, v, 1.0);
        // Frame 4 is 3 sigma away from both ends: linear motion is kept.
        for i in 0..v {
            for c in 0..3 {
                assert!((y[4 * v + i][c] - x[4 * v + i][c]).abs() < 1e-12);
            }
        }
        // Constant coordinates stay constant at the ends too.
        assert!((y[0][1] - 1.0).abs() < 1e-12 && (y[1][2] - 3.0).abs() < 1e-12);
        // At the first frame the window is one-sided, so it is pulled forward.
        assert!(y[0][0] > 0.1);
    }

    #[test]
    fn per_frame_fairing_reduces_noise_and_cotangent_rows_sum_to_zero() {
        let seq = bar();
        let pattern = vertex_pattern(&seq).unwrap();
        let lap = cotangent_laplacian(&seq, &pattern, seq.frame(2)).unwrap();
        let ones = vec![1.0; seq.n_vertices()];
        let mut y = vec![0.0; seq.n_vertices()];
        lap.mul_dense(&ones, &mut y, 1).unwrap();
        assert!(y.iter().all(|r| r.abs() < 1e-12));
        // The benchmark's bar (finer than the one above, whose long thin
        // triangles shrink as fast as the noise goes).
        let seq = BarShape::default().bending_sequence(3, 1.0).unwrap();
        let noisy = Corruption::Iid(0.3).apply(&seq, 1).unwrap();
        let (results, _) = per_frame_fairing(&noisy, 0.05, 2).unwrap();
        let before = rms_error(&seq, noisy.positions());
        let after = rms_error(&seq, &results[1]);
        assert!(after < 0.9 * before, "{after} vs {before}");
    }
}
