//! Factorisation benchmark: meshseq (faer) against CHOLMOD and Eigen on the
//! space-time systems of the shared sequences. Run through
//! `benches/run_factor_bench.sh`, which compiles the C/C++ programs and
//! passes their paths in `MESHSEQ_CHOLMOD_BENCH` / `MESHSEQ_EIGEN_BENCH`.
//!
//! Environment: `MESHSEQ_DATA_DIR` (default `../shared/data`),
//! `MESHSEQ_BENCH_RUNS` (timed repetitions, default 5; medians are
//! reported), `MESHSEQ_BENCH_STUDY=1` (also time every ordering/parallel
//! variant), `MESHSEQ_BENCH_OUT` (where the Matrix Market files go),
//! `MESHSEQ_EIGEN_MAX_N` (largest system given to Eigen, default 100000).
//! Arguments: names of the sequences to run (default: all).

use std::fmt::Write as _;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;

use meshseq::CsrMatrix;
use meshseq::{Diagonal, Factor, FactorOptions, Ordering, SystemSpec};
use meshseq::{MeshSequence, SequenceOptions};

/// The system's stiffness and mass: the 3D+t operator of the sequence
/// (beta 1, cotangent dual, default quadrature).
fn operator(seq: &MeshSequence) -> (CsrMatrix, Vec<f64>) {
    let op = meshseq::Laplacian::new(Arc::new(seq.clone()), &Default::default())
        .expect("the operator of a shared sequence");
    (op.stiffness().clone(), op.mass().to_vec())
}

struct Case {
    name: &'static str,
    alpha: f64,
    anchors: Option<(Vec<u32>, Vec<f64>)>,
}

impl Case {
    fn diagonal(&self) -> Diagonal<'_> {
        match &self.anchors {
            None => Diagonal::None,
            Some((i, w)) => Diagonal::Sparse {
                indices: i,
                weights: w,
            },
        }
    }
}

/// alpha = 1 (`M - W`), and alpha = 0 with soft anchors: `kappa` = 1e5 x the
/// mean diagonal of `-W` (SPEC §6) on 4 vertices per frame.
fn cases(s: &CsrMatrix, v: usize, k: usize) -> Vec<Case> {
    let n = s.n();
    let mean_diag = (0..n).map(|i| -s.get(i, i)).sum::<f64>() / n as f64;
    let per_frame = 4;
    let idx: Vec<u32> = (0..k)
        .flat_map(|f| (0..per_frame).map(move |a| (f * v + a * v / per_frame) as u32))
        .collect();
    let w = vec![1e5 * mean_diag; idx.len()];
    vec![
        Case {
            name: "M - W",
            alpha: 1.0,
            anchors: None,
        },
        Case {
            name: "-W + anchors",
            alpha: 0.0,
            anchors: Some((idx, w)),
        },
    ]
}

fn median(mut t: Vec<f64>) -> f64 {
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// Median time of `runs` calls of `f`, and the last result. Each result is
/// dropped before the next call, so at most one (large) factor is alive.
fn time<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut times = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs {
        drop(last.take());
        let t0 = Instant::now();
        let out = f();
        times.push(t0.elapsed().as_secs_f64());
        last = Some(out);
    }
    (median(times), last.expect("runs >= 1"))
}

/// Timings of one solver on one system (seconds; fill = nnz(L)).
#[derive(Debug, Clone, Copy, Default)]
struct Timing {
    symbolic: f64,
    numeric: f64,
    solve: f64,
    fill: f64,
    residual: f64,
}

/// The right-hand side all three solvers use: column c, row i = 1 + ((i * (c+1)) % 7).
fn rhs(n: usize, nrhs: usize) -> Vec<f64> {
    (0..nrhs)
        .flat_map(|c| (0..n).map(move |i| 1.0 + ((i * (c + 1)) % 7) as f64))
        .collect()
}

fn relative_residual(s: &CsrMatrix, mass: &[f64], case: &Case, x: &[f64], b: &[f64]) -> f64 {
    let n = s.n();
    let nrhs = b.len() / n;
    let mut d = vec![0.0; n];
    if let Some((idx, w)) = &case.anchors {
        for (&i, &wi) in idx.iter().zip(w) {
            d[i as usize] += wi;
        }
    }
    let mut sx = vec![0.0; x.len()];
    s.mul_dense(x, &mut sx, nrhs).expect("sizes");
    let mut worst = 0.0f64;
    for c in 0..nrhs {
        let (mut r2, mut b2) = (0.0, 0.0);
        for i in 0..n {
            let ax = (case.alpha * mass[i] + d[i]) * x[c * n + i] - sx[c * n + i];
            r2 += (ax - b[c * n + i]).powi(2);
            b2 += b[c * n + i].powi(2);
        }
        worst = worst.max((r2 / b2).sqrt());
    }
    worst
}

/// Times `Factor::new` (analysis + numeric), `refactor` (numeric only) and a
/// 4-column solve. The analysis time is the difference of the first two.
fn bench_meshseq(
    s: &CsrMatrix,
    mass: &[f64],
    v: usize,
    case: &Case,
    opts: &FactorOptions,
    runs: usize,
) -> (Timing, f64) {
    let spec = SystemSpec {
        stiffness: s,
        mass,
        alpha: case.alpha,
        diagonal: case.diagonal(),
        free: None,
        n_vertices: Some(v),
    };
    let (t_new, f) = time(runs, || Factor::new(&spec, opts).expect("factorisation"));
    let (t_num, _) = time(runs, || {
        f.refactor(case.alpha, case.diagonal()).expect("refactor")
    });
    let b = rhs(s.n(), 4);
    let mut x = vec![0.0; b.len()];
    let (t_solve, _) = time(runs, || f.solve_into(&b, &mut x, 4).expect("solve"));
    let timing = Timing {
        symbolic: (t_new - t_num).max(0.0),
        numeric: t_num,
        solve: t_solve,
        fill: f.fill() as f64,
        residual: relative_residual(s, mass, case, &x, &b),
    };
    (timing, t_new)
}

/// Writes `A = alpha M - S + diag(d)` as a symmetric Matrix Market file (lower triangle).
fn write_matrix_market(
    path: &Path,
    s: &CsrMatrix,
    mass: &[f64],
    case: &Case,
) -> std::io::Result<()> {
    let n = s.n();
    let mut d: Vec<f64> = mass.iter().map(|m| case.alpha * m).collect();
    if let Some((idx, w)) = &case.anchors {
        for (&i, &wi) in idx.iter().zip(w) {
            d[i as usize] += wi;
        }
    }
    let p = s.pattern();
    let nnz_lower = (0..n)
        .map(|i| p.row(i).iter().filter(|&&j| j as usize <= i).count())
        .sum::<usize>();
    let mut out = BufWriter::new(std::fs::File::create(path)?);
    writeln!(out, "%%MatrixMarket matrix coordinate real symmetric")?;
    writeln!(out, "{n} {n} {nnz_lower}")?;
    let mut line = String::new();
    for (i, &di) in d.iter().enumerate() {
        for q in p.indptr()[i]..p.indptr()[i + 1] {
            let j = p.indices()[q] as usize;
            if j <= i {
                let a = -s.values()[q] + if i == j { di } else { 0.0 };
                line.clear();
                writeln!(line, "{} {} {:.17e}", i + 1, j + 1, a).expect("string");
                out.write_all(line.as_bytes())?;
            }
        }
    }
    out.flush()
}

/// Runs an external benchmark program on `mtx`; it prints
/// `symbolic <s> numeric <s> solve <s> fill <n> residual <r>` on one line.
fn run_external(program: &Path, mtx: &Path, runs: usize) -> Option<Timing> {
    let out = Command::new(program)
        .arg(mtx)
        .arg(runs.to_string())
        .output()
        .ok()?;
    if !out.status.success() {
        eprintln!(
            "{} failed: {}",
            program.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().find(|l| l.starts_with("symbolic "))?;
    let words: Vec<&str> = line.split_whitespace().collect();
    let get = |key: &str| -> Option<f64> {
        let p = words.iter().position(|w| *w == key)?;
        words.get(p + 1)?.parse().ok()
    };
    if let Some(extra) = text.lines().find(|l| l.starts_with("info ")) {
        eprintln!("    {}: {extra}", program.file_name()?.to_string_lossy());
    }
    Some(Timing {
        symbolic: get("symbolic")?,
        numeric: get("numeric")?,
        solve: get("solve")?,
        fill: get("fill")?,
        residual: get("residual")?,
    })
}

fn load(data: &Path, name: &str) -> MeshSequence {
    meshseq::io::read_obj_sequence(&data.join(name), None, SequenceOptions::default())
        .unwrap_or_else(|e| panic!("loading {name}: {e}"))
}

fn env_path(key: &str) -> Option<PathBuf> {
    std::env::var_os(key)
        .map(PathBuf::from)
        .filter(|p| p.exists())
}

fn ratio(a: f64, b: Option<f64>) -> String {
    b.map_or("-".into(), |b| format!("{:.2}", a / b))
}

fn opts_label(o: &FactorOptions) -> String {
    format!(
        "{:?}{}{}",
        o.ordering,
        if o.supernodal { "" } else { " simplicial" },
        if o.parallel { " par" } else { " seq" }
    )
}

/// Ordering and parallel variants, end to end (analysis + numeric) first.
fn study(s: &CsrMatrix, mass: &[f64], v: usize, case: &Case, runs: usize) {
    // Every ordering sequentially, and the parallel mode with the default ordering.
    let mut variants: Vec<FactorOptions> =
        [Ordering::Metis, Ordering::MetisFrameGraph, Ordering::Amd]
            .into_iter()
            .map(|ordering| FactorOptions {
                ordering,
                supernodal: true,
                parallel: false,
            })
            .collect();
    variants.push(FactorOptions {
        parallel: true,
        ..FactorOptions::default()
    });
    if s.n() <= 100_000 {
        variants.push(FactorOptions {
            supernodal: false,
            ..FactorOptions::default()
        });
    }
    for o in variants {
        let (t, t_new) = bench_meshseq(s, mass, v, case, &o, runs);
        println!(
            "  study {:<28} new {:>8.4} s = analysis {:>8.4} + numeric {:>8.4}; solve {:>8.4} s; nnz(L) {:>11}",
            opts_label(&o),
            t_new,
            t.symbolic,
            t.numeric,
            t.solve,
            t.fill
        );
    }
}

fn main() {
    let data = env_path("MESHSEQ_DATA_DIR")
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"));
    let runs: usize = std::env::var("MESHSEQ_BENCH_RUNS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(5);
    let do_study = std::env::var("MESHSEQ_BENCH_STUDY").is_ok_and(|v| v == "1");
    let out_dir = env_path("MESHSEQ_BENCH_OUT").unwrap_or_else(std::env::temp_dir);
    let (cholmod, eigen) = (
        env_path("MESHSEQ_CHOLMOD_BENCH"),
        env_path("MESHSEQ_EIGEN_BENCH"),
    );
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    let names: Vec<&str> = ["elastic-cow", "samba", "horse-gallop"]
        .into_iter()
        .filter(|n| args.is_empty() || args.iter().any(|a| a == n))
        .collect();
    let eigen_max_n: usize = std::env::var("MESHSEQ_EIGEN_MAX_N")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(100_000);
    let opts = FactorOptions::default();
    println!(
        "meshseq default options: {}; {runs} runs, medians",
        opts_label(&opts)
    );
    let mut table = String::new();
    let mut numeric_table = String::new();
    let cn_of = |c: Option<Timing>| c.map(|c| c.numeric);
    for name in names {
        let seq = load(&data, name);
        let (v, k) = (seq.n_vertices(), seq.n_frames());
        let (s, mass) = operator(&seq);
        for case in cases(&s, v, k) {
            println!("{name} (V = {v}, K = {k}, n = {}), {}:", s.n(), case.name);
            if do_study {
                study(&s, &mass, v, &case, runs);
            }
            let (m, _) = bench_meshseq(&s, &mass, v, &case, &opts, runs);
            // The other numeric factorisation: faer's sequential one or the
            // subtree-parallel one, whichever is not the default.
            let other_opts = FactorOptions {
                parallel: !opts.parallel,
                ..opts
            };
            let (o, _) = bench_meshseq(&s, &mass, v, &case, &other_opts, runs);
            let mtx = out_dir.join(format!(
                "meshseq-{name}-{}.mtx",
                if case.alpha > 0.0 {
                    "alpha1"
                } else {
                    "anchors"
                }
            ));
            write_matrix_market(&mtx, &s, &mass, &case).expect("writing Matrix Market file");
            let c = cholmod.as_deref().and_then(|p| run_external(p, &mtx, runs));
            // Eigen's simplicial LLT takes ~1 min per factorisation at n = 70k
            // and grows much faster than n: skipped above `eigen_max_n`.
            let e = eigen
                .as_deref()
                .filter(|_| s.n() <= eigen_max_n)
                .and_then(|p| run_external(p, &mtx, runs));
            let _ = std::fs::remove_file(&mtx);
            let other_label = if other_opts.parallel { "par" } else { "seq" };
            println!(
                "  meshseq {other_label}: analysis {:>8.4} s  numeric {:>8.4} s  solve(4) {:>8.4} s  residual {:.1e}",
                o.symbolic, o.numeric, o.solve, o.residual
            );
            let (seq_t, par_t) = if other_opts.parallel { (m, o) } else { (o, m) };
            writeln!(
                numeric_table,
                "| {name} | {} | {:.3} | {:.3} | {:.2} | {} | {} | {:.4} | {:.4} | {} |",
                case.name,
                seq_t.numeric,
                par_t.numeric,
                par_t.numeric / seq_t.numeric,
                ratio(seq_t.numeric, cn_of(c)),
                ratio(par_t.numeric, cn_of(c)),
                seq_t.solve,
                par_t.solve,
                ratio(par_t.symbolic, c.map(|c| c.symbolic)),
            )
            .expect("string");
            for (label, t) in [("meshseq", Some(m)), ("CHOLMOD", c), ("Eigen", e)] {
                if let Some(t) = t {
                    println!(
                        "  {label:<8} analysis {:>8.4} s  numeric {:>8.4} s  solve(4) {:>8.4} s  nnz(L) {:>11}  residual {:.1e}",
                        t.symbolic, t.numeric, t.solve, t.fill, t.residual
                    );
                }
            }
            let cn = c.map(|c| c.numeric);
            let en = e.map(|e| e.numeric);
            writeln!(
                table,
                "| {name} | {} | {} | {:.3} | {:.3} | {:.4} | {:.2e} | {} / {} | {} / {} | {} / {} | {} / {} |",
                case.name,
                s.n(),
                m.symbolic,
                m.numeric,
                m.solve,
                m.fill,
                ratio(m.symbolic, c.map(|c| c.symbolic)),
                ratio(m.symbolic, e.map(|e| e.symbolic)),
                ratio(m.numeric, cn),
                ratio(m.numeric, en),
                ratio(m.solve, c.map(|c| c.solve)),
                ratio(m.solve, e.map(|e| e.solve)),
                ratio(m.fill, c.map(|c| c.fill)),
                ratio(m.fill, e.map(|e| e.fill)),
            )
            .expect("string");
        }
    }
    println!();
    println!(
        "| sequence | system | n | meshseq analysis (s) | numeric (s) | solve 4 cols (s) | nnz(L) | analysis vs CHOLMOD / Eigen | numeric vs CHOLMOD / Eigen | solve vs CHOLMOD / Eigen | nnz(L) vs CHOLMOD / Eigen |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    print!("{table}");
    println!();
    println!(
        "| sequence | system | numeric seq (s) | numeric par (s) | par / seq | seq vs CHOLMOD | par vs CHOLMOD | solve seq (s) | solve par (s) | analysis vs CHOLMOD |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    print!("{numeric_table}");
}
