//! `meshseq smoothing-quality --data DIR [--cases ..] [--noise ..] [grids]`:
//! the smoothing quality benchmark of docs/BENCHMARKS.md. Each case's
//! sequence is corrupted by each noise model, every method is run over its
//! grid ([`run_case`]), and the table of each method's best RMS error (in
//! mean edge lengths of the clean sequence) is printed as Markdown, then the
//! median seconds per step of space-time smoothing and of per-frame fairing.
//! Progress goes to stderr.

use std::sync::Arc;
use std::time::Instant;

use meshseq::{BarShape, MeshSequence, SequenceOptions};
use meshseq_cli::experiments::smoothing_quality::{
    CaseResult, Corruption, Grids, median, run_case,
};
use serde_json::json;

use crate::cli::SmoothingQualityArgs;
use crate::error::{CliError, CliResult, io_error};
use crate::sequence_io;

fn parse_case(s: &str) -> CliResult<(String, Option<usize>)> {
    match s.split_once(':') {
        None => Ok((s.to_string(), None)),
        Some((name, frames)) => match frames.parse::<usize>() {
            Ok(k) if k >= 2 => Ok((name.to_string(), Some(k))),
            _ => Err(CliError::usage(format!(
                "--cases: '{s}': FRAMES must be a whole number >= 2"
            ))),
        },
    }
}

fn parse_noise(s: &str) -> CliResult<Corruption> {
    let bad = || {
        CliError::usage(format!(
            "--noise: '{s}' is not MODEL:LEVEL with MODEL iid, normals or rigid and LEVEL >= 0"
        ))
    };
    let (model, level) = s.split_once(':').ok_or_else(bad)?;
    let level: f64 = level.parse().map_err(|_| bad())?;
    if !(level.is_finite() && level >= 0.0) {
        return Err(bad());
    }
    match model {
        "iid" => Ok(Corruption::Iid(level)),
        "normals" => Ok(Corruption::AlongNormals(level)),
        "rigid" => Ok(Corruption::RigidJitter(level)),
        _ => Err(bad()),
    }
}

/// The clean sequence of a case: the procedural bar, or the first `frames`
/// frames of `data/name`.
fn load_case(
    args: &SmoothingQualityArgs,
    name: &str,
    frames: Option<usize>,
) -> CliResult<MeshSequence> {
    if name == "bar" {
        return Ok(BarShape::default()
            .bending_sequence(frames.unwrap_or(24), std::f64::consts::FRAC_PI_2)?);
    }
    let full = sequence_io::load(&args.data.join(name), Default::default())?;
    let k = frames.unwrap_or(full.n_frames()).min(full.n_frames());
    let v = full.n_vertices();
    Ok(MeshSequence::with_connectivity(
        Arc::clone(full.connectivity()),
        k,
        full.positions()[..k * v].to_vec(),
        Some(full.times()[..k].to_vec()),
        SequenceOptions::default(),
    )?)
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

pub fn run(args: &SmoothingQualityArgs) -> CliResult<()> {
    let cases = args
        .cases
        .iter()
        .map(|s| parse_case(s))
        .collect::<CliResult<Vec<_>>>()?;
    let noises = args
        .noise
        .iter()
        .map(|s| parse_noise(s))
        .collect::<CliResult<Vec<_>>>()?;
    if args.steps == 0 {
        return Err(CliError::usage("--steps must be >= 1"));
    }
    let grids = Grids {
        space_time_strengths: args.strengths.clone(),
        relative_betas: args.betas.clone(),
        steps: args.steps,
        fairing_strengths: args.fairing_strengths.clone(),
        sigmas: args.sigmas.clone(),
    };
    let start = Instant::now();
    let mut rows: Vec<(String, usize, usize, String, CaseResult)> = Vec::new();
    let mut records = Vec::new();
    for (name, frames) in &cases {
        let clean = load_case(args, name, *frames)?;
        eprintln!(
            "[{:.0} s, load {}] {name}: V = {}, K = {}",
            start.elapsed().as_secs_f64(),
            load_average(),
            clean.n_vertices(),
            clean.n_frames()
        );
        for noise in &noises {
            let noisy = Arc::new(noise.apply(&clean, args.seed)?);
            let label = noise.label();
            let result = run_case(&clean, &noisy, &grids, &mut |msg| {
                eprintln!(
                    "[{:.0} s, load {}] {name} {label}: {msg}",
                    start.elapsed().as_secs_f64(),
                    load_average()
                )
            })?;
            records.push(json!({
                "sequence": name,
                "vertices": clean.n_vertices(),
                "frames": clean.n_frames(),
                "noise": label,
                "noisy": result.noisy,
                "fairing": {"rms": result.fairing.rms, "parameters": result.fairing.parameters},
                "temporal": {"rms": result.temporal.rms, "parameters": result.temporal.parameters},
                "cascade": {"rms": result.cascade.rms, "parameters": result.cascade.parameters},
                "space_time": {"rms": result.space_time.rms, "parameters": result.space_time.parameters},
                "space_time_grid": result.space_time_grid.iter().map(|&(s, b, n, e)| json!({
                    "strength": s, "beta_relative": b, "steps": n, "rms": e})).collect::<Vec<_>>(),
                "space_time_failures": result.space_time_failures,
                "space_time_step_seconds": result.space_time_step_seconds,
                "fairing_step_seconds": result.fairing_step_seconds,
            }));
            if let Some(path) = &args.json {
                let text = serde_json::to_string_pretty(&records).expect("JSON of numbers");
                std::fs::write(path, text).map_err(|e| io_error(path, e))?;
            }
            rows.push((
                name.clone(),
                clean.n_vertices(),
                clean.n_frames(),
                label,
                result,
            ));
        }
    }
    say!("load average at the end: {}", load_average());
    say!("");
    say!(
        "| sequence (V, K) | noise | noisy | per-frame fairing | temporal Gaussian | fairing + temporal | space-time | space-time / best baseline |"
    );
    say!("|---|---|---|---|---|---|---|---|");
    for (name, v, k, label, r) in &rows {
        let cell = |b: &meshseq_cli::experiments::smoothing_quality::Best| {
            format!("{:.3} ({})", b.rms, b.parameters)
        };
        say!(
            "| {name} ({v}, {k}) | {label} | {:.3} | {} | {} | {} | {} | {:.3} |",
            r.noisy,
            cell(&r.fairing),
            cell(&r.temporal),
            cell(&r.cascade),
            cell(&r.space_time),
            r.space_time.rms / r.best_baseline().rms
        );
    }
    say!("");
    say!(
        "| sequence (V, K) | space-time step, median s | per-frame fairing step (all frames), median s | ratio |"
    );
    say!("|---|---|---|---|");
    let mut done: Vec<&str> = Vec::new();
    for (name, v, k, _, _) in &rows {
        if done.contains(&name.as_str()) {
            continue;
        }
        done.push(name);
        let (mut st, mut pf) = (Vec::new(), Vec::new());
        for (_, _, _, _, r) in rows.iter().filter(|row| &row.0 == name) {
            st.extend(&r.space_time_step_seconds);
            pf.extend(&r.fairing_step_seconds);
        }
        let (a, b) = (median(&st), median(&pf));
        say!("| {name} ({v}, {k}) | {a:.3} | {b:.3} | {:.1} |", a / b);
    }
    Ok(())
}
