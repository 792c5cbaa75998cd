//! What works on noisy captures: each shared sequence with seeded Gaussian
//! noise of 0.05, 0.1, 0.3 and 0.5 mean edge lengths (i.i.d. per vertex,
//! frame and coordinate, and along the vertex normals), through validation,
//! the operator (both duals, beta 1e-4, 1, 1e4), a factorisation of
//! `M/l^2 - W` (`l` the mean edge length) for each operator and one
//! space-time ARAP edit on each cotangent operator. Prints a Markdown table,
//! then the message of every failure.
//!
//! Run with
//! `cargo run --release --example noisy_reliability -- DATA_DIR [FRAMES] [SEQ...]`
//! (`DATA_DIR` the folder of the shared sequences; `FRAMES` the number of
//! leading frames of each sequence used, default all; `SEQ` the folders,
//! default `elastic-cow samba horse-gallop`). The table in
//! `docs/RELIABILITY.md` ("Noisy captures") is of all 24 frames of
//! elastic-cow (`FRAMES` 24, 14 min) and the first 6 frames of samba and
//! horse-gallop (`FRAMES` 6, 12 min for the two), on a 2-core machine at
//! load average 13.
//!
//! Cells:
//! * validation: `ok`, or the error kind under `DegeneratePolicy::Fail`
//!   followed by `skip: z/c`, the sequence accepted under
//!   `DegeneratePolicy::Skip` with `z` zero-area and `c` collapsing pairs
//!   (the operators are then built with the same policy);
//! * operators: `ok` or the error kind;
//! * factor: of the operators built, how many factorised and solved
//!   `(M/l^2 - W) x = M 1 / l^2` to the constant 1 within `1e-8`
//!   (constants are in the kernel of `W`);
//! * ARAP: the space-time iterations of the edit of [`arap_edit`] at beta
//!   1e-4 / 1 / 1e4, when it converged to a finite result that moved the
//!   handles to their targets (`N?` when it did not, else the error kind);
//! * flips: (triangle, interval) pairs whose normal turns by more than 90°
//!   between consecutive frames; depth: the deepest bisection of the
//!   adaptive time quadrature over the six operators (the limit is 30);
//!   s: wall-clock seconds of the row.

use std::sync::Arc;
use std::time::Instant;

use meshseq::geometry::{self, Vec3};
use meshseq::{
    ArapOptions, ArapSession, DegeneratePolicy, Diagonal, Error, Factor, FactorOptions, KeyFrame,
    KeyFrameMethod, Laplacian, LaplacianOptions, MeshSequence, Noise, NoiseModel, SequenceOptions,
    SpatialDual, SystemSpec,
};

const LEVELS: [f64; 4] = [0.05, 0.1, 0.3, 0.5];
const BETAS: [f64; 3] = [1e-4, 1.0, 1e4];
const DUALS: [SpatialDual; 2] = [SpatialDual::Cotangent, SpatialDual::Barycentric];

/// A row's failures: `(step, message)`.
type Failures = Vec<(String, String)>;

/// `ok`, or the error's kind with its message recorded under `step`.
fn outcome<T>(r: &Result<T, Error>, step: &str, failures: &mut Failures) -> String {
    match r {
        Ok(_) => "ok".into(),
        Err(e) => {
            failures.push((step.into(), e.message().into()));
            format!("{:?}", e.kind())
        }
    }
}

/// Factorises `M/l^2 - W` and solves for the constant: the largest error.
fn factor_error(lap: &Laplacian) -> Result<f64, Error> {
    let seq = lap.sequence();
    let l = seq.mean_edge_length();
    let alpha = 1.0 / (l * l);
    let factor = Factor::new(
        &SystemSpec {
            stiffness: lap.stiffness(),
            mass: lap.mass(),
            alpha,
            diagonal: Diagonal::None,
            free: None,
            n_vertices: Some(seq.n_vertices()),
        },
        &FactorOptions::default(),
    )?;
    let rhs: Vec<f64> = lap.mass().iter().map(|m| alpha * m).collect();
    let x = factor.solve(&rhs, 1)?;
    Ok(x.iter().map(|xi| (xi - 1.0).abs()).fold(0.0, f64::max))
}

/// One ARAP edit of the middle frame: the vertices within a tenth of the
/// frame's bounding-box diagonal `d` of vertex 0 translated by `d/10` along
/// x, those farther from it than 70% of the farthest one held. Its
/// iterations, whether it converged, and how far vertex 0 moved, in `d`.
fn arap_edit(lap: &Laplacian) -> Result<(usize, bool, f64), Error> {
    let seq = lap.sequence();
    let k = seq.n_frames() / 2;
    let p = seq.frame(k);
    let (lo, hi) = geometry::bounding_box(p);
    let d = geometry::norm(geometry::sub(hi, lo));
    let dist: Vec<f64> = p
        .iter()
        .map(|&x| geometry::norm(geometry::sub(x, p[0])))
        .collect();
    let far = dist.iter().copied().fold(0.0, f64::max);
    let handles = (0..p.len())
        .filter_map(|i| {
            let x = p[i];
            if dist[i] <= 0.1 * d {
                Some((i as u32, [x[0] + 0.1 * d, x[1], x[2]]))
            } else {
                (dist[i] >= 0.7 * far).then_some((i as u32, x))
            }
        })
        .collect();
    let mut session = ArapSession::with_laplacian(
        lap,
        ArapOptions {
            beta: lap.options().beta,
            ..ArapOptions::default()
        },
    )?;
    session.add_key_frame(KeyFrame::Handles {
        frame: k,
        handles,
        method: KeyFrameMethod::Arap,
    })?;
    let stats = session.deform(None)?;
    let moved = geometry::norm(geometry::sub(session.frame(k)[0], p[0])) / d;
    Ok((stats.iterations, stats.converged, moved))
}

/// Unit normal of every (frame, triangle), frame-major.
fn normals(seq: &MeshSequence) -> Vec<Vec3> {
    (0..seq.n_frames())
        .flat_map(|k| {
            let p = seq.frame(k);
            seq.connectivity().triangles().iter().map(move |t| {
                let [a, b, c] = t.map(|i| p[i as usize]);
                let n = geometry::cross(geometry::sub(b, a), geometry::sub(c, a));
                geometry::scale(1.0 / geometry::norm(n), n)
            })
        })
        .collect()
}

/// The (triangle, interval) pairs whose normal turns by more than 90°.
fn flips(seq: &MeshSequence) -> usize {
    let n = normals(seq);
    let f = seq.n_triangles();
    (0..n.len() - f)
        .filter(|&i| geometry::dot(n[i], n[i + f]) < 0.0)
        .count()
}

/// The sequence's first `frames` frames (all when `None`).
fn prefix(seq: MeshSequence, frames: Option<usize>) -> Result<MeshSequence, Error> {
    let k = frames.map_or(seq.n_frames(), |k| k.min(seq.n_frames()));
    if k == seq.n_frames() {
        return Ok(seq);
    }
    let v = seq.n_vertices();
    MeshSequence::with_connectivity(
        seq.connectivity().clone(),
        k,
        seq.positions()[..k * v].to_vec(),
        Some(seq.times()[..k].to_vec()),
        SequenceOptions::default(),
    )
}

/// The cells of one noisy sequence from validation to depth; the message
/// of each failure goes to `failures`.
fn row(clean: &MeshSequence, noise: Noise, failures: &mut Failures) -> Result<Vec<String>, Error> {
    let strict = noise.apply(clean, SequenceOptions::default());
    let mut cells = vec![outcome(&strict, "validation", failures)];
    let (seq, degenerate) = match strict {
        Ok(seq) => (seq, DegeneratePolicy::Fail),
        Err(_) => {
            let skip = SequenceOptions {
                degenerate: DegeneratePolicy::Skip,
            };
            let seq = noise.apply(clean, skip)?;
            let d = seq.degeneracies();
            cells[0] += &format!(", skip: {}/{}", d.zero_area.len(), d.collapsing.len());
            (seq, DegeneratePolicy::Skip)
        }
    };
    let seq = Arc::new(seq);
    let mut depth = 0;
    let (mut factored, mut built) = (0, 0);
    let mut iterations = Vec::new();
    for dual in DUALS {
        for beta in BETAS {
            let step = format!("{dual:?} beta {beta:e}");
            let lap = Laplacian::new(
                seq.clone(),
                &LaplacianOptions {
                    beta,
                    spatial_dual: dual,
                    degenerate,
                    ..Default::default()
                },
            );
            cells.push(outcome(&lap, &step, failures));
            let Ok(lap) = lap else { continue };
            built += 1;
            depth = depth.max(lap.quadrature_stats().max_depth);
            match factor_error(&lap) {
                Ok(e) if e <= 1e-8 => factored += 1,
                Ok(e) => failures.push((format!("{step}, factor"), format!("max |x - 1| = {e:e}"))),
                Err(e) => {
                    failures.push((format!("{step}, factor"), format!("{:?}: {e}", e.kind())))
                }
            }
            if dual == SpatialDual::Cotangent {
                iterations.push(match arap_edit(&lap) {
                    Ok((it, true, moved)) if (moved - 0.1).abs() < 0.01 => it.to_string(),
                    Ok((it, converged, moved)) => {
                        failures.push((
                            format!("{step}, ARAP"),
                            format!("converged: {converged}, {it} iterations, vertex 0 moved {moved:.3} d"),
                        ));
                        format!("{it}?")
                    }
                    Err(e) => {
                        failures.push((format!("{step}, ARAP"), e.message().into()));
                        format!("{:?}", e.kind())
                    }
                });
            }
        }
    }
    cells.push(format!("{factored}/{built}"));
    cells.push(iterations.join(" / "));
    cells.push(flips(&seq).to_string());
    cells.push(depth.to_string());
    Ok(cells)
}

fn main() -> Result<(), Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let Some(dir) = args.first().map(std::path::PathBuf::from) else {
        eprintln!("usage: noisy_reliability DATA_DIR [FRAMES] [SEQ...]");
        std::process::exit(2);
    };
    let frames: Option<usize> =
        match args.get(1) {
            Some(s) => Some(s.parse().map_err(|_| {
                Error::invalid_argument(format!("FRAMES must be a count, got {s:?}"))
            })?),
            None => None,
        };
    let names: Vec<&str> = if args.len() > 2 {
        args[2..].iter().map(String::as_str).collect()
    } else {
        vec!["elastic-cow", "samba", "horse-gallop"]
    };
    let mut header = ["sequence", "noise", "level", "validation"]
        .map(String::from)
        .to_vec();
    for dual in ["cot", "bary"] {
        for beta in ["1e-4", "1", "1e4"] {
            header.push(format!("{dual} {beta}"));
        }
    }
    header.extend(["factor", "ARAP cot it", "flips", "depth", "s"].map(String::from));
    println!("| {} |", header.join(" | "));
    println!("|{}", "---|".repeat(header.len()));
    let mut messages = Vec::new();
    for name in names {
        let full =
            meshseq::io::read_obj_sequence(&dir.join(name), None, SequenceOptions::default())?;
        let clean = prefix(full, frames)?;
        let label = format!("{name} (K={})", clean.n_frames());
        for model in [NoiseModel::Isotropic, NoiseModel::AlongNormals] {
            for level in LEVELS {
                let start = Instant::now();
                let noise = Noise {
                    model,
                    level,
                    seed: 1,
                };
                let mut failures = Vec::new();
                let cells = row(&clean, noise, &mut failures)?;
                println!(
                    "| {label} | {model:?} | {level} | {} | {:.0} |",
                    cells.join(" | "),
                    start.elapsed().as_secs_f64()
                );
                for (step, message) in failures {
                    messages.push(format!("{label}, {model:?} {level}, {step}: {message}"));
                }
            }
        }
    }
    if !messages.is_empty() {
        println!();
        for m in messages {
            println!("* {m}");
        }
    }
    Ok(())
}
