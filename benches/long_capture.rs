//! Long captures (`cargo bench --bench long_capture`; the shared data must be
//! at `../shared/data` or `$MESHSEQ_DATA_DIR`).
//!
//! The same edit — a 9-frame window in the middle of the sequence, whole
//! mesh, default options, the key frame in the middle of the window with its
//! 3% lowest vertices lifted by 10% of the frame's height and its top 10%
//! held — on samba (9971 vertices, 25 frames) and on a 600-frame capture made
//! by playing samba forwards and backwards (frames 0..24..0..). Measured:
//! session creation + first deform (operator, factorisations, static
//! key-frame edit and iterations), wall-clock seconds and the peak resident
//! memory it adds above the loaded sequence, two ways, in the same run:
//!
//! * *window*: [`ArapSession::new`], which assembles the operator of the
//!   frames the window touches only (`k0-1 ..= k1+1`);
//! * *whole*: the operator of the whole sequence, then
//!   [`ArapSession::with_laplacian`] (what `ArapSession::new` did before).
//!
//! Also the paper-scale edit: samba, window of 19 frames, whole mesh,
//! exactly 10 iterations (both stopping rules off), factorisation included.
//!
//! Every case runs in a process of its own (the bench runs itself with
//! `MESHSEQ_LONG_CAPTURE_CASE`), so that the peak memory is that case's:
//! the peak is reset (`/proc/self/clear_refs`) once the sequence is loaded.
//! Medians over the runs; the whole-operator case on 600 frames runs once.
//! `cargo bench --bench long_capture -- 0,2` runs only the cases listed
//! (numbered from 0 in the order printed).

use std::path::PathBuf;
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;

use meshseq::geometry::Vec3;
use meshseq::{
    ArapOptions, ArapSession, KeyFrame, Laplacian, LaplacianOptions, MeshSequence, SequenceOptions,
};

const CASE_VAR: &str = "MESHSEQ_LONG_CAPTURE_CASE";
const RUNS: usize = 3;

#[derive(Clone, Copy, PartialEq)]
enum Assembly {
    Window,
    Whole,
}

#[derive(Clone, Copy)]
struct Case {
    name: &'static str,
    frames: usize,
    window: (usize, usize),
    assembly: Assembly,
    /// Exactly this many iterations (stopping rules off), else the defaults.
    iterations: Option<usize>,
}

const CASES: [Case; 6] = [
    Case {
        name: "samba 25 frames, window 8..16",
        frames: 25,
        window: (8, 16),
        assembly: Assembly::Window,
        iterations: None,
    },
    Case {
        name: "samba 25 frames, window 8..16",
        frames: 25,
        window: (8, 16),
        assembly: Assembly::Whole,
        iterations: None,
    },
    Case {
        name: "ping-pong 600 frames, window 296..304",
        frames: 600,
        window: (296, 304),
        assembly: Assembly::Window,
        iterations: None,
    },
    Case {
        name: "ping-pong 600 frames, window 296..304",
        frames: 600,
        window: (296, 304),
        assembly: Assembly::Whole,
        iterations: None,
    },
    Case {
        name: "paper scale: samba, window 3..21, 10 iterations",
        frames: 25,
        window: (3, 21),
        assembly: Assembly::Window,
        iterations: Some(10),
    },
    Case {
        name: "paper scale: samba, window 3..21, 10 iterations",
        frames: 25,
        window: (3, 21),
        assembly: Assembly::Whole,
        iterations: Some(10),
    },
];

fn data_dir() -> PathBuf {
    std::env::var_os("MESHSEQ_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"))
}

/// Samba, or samba played forwards and backwards to `frames` frames (frame
/// times 0, 1, 2, ...).
fn sequence(frames: usize) -> Arc<MeshSequence> {
    let samba =
        meshseq::io::read_obj_sequence(&data_dir().join("samba"), None, SequenceOptions::default())
            .expect("samba loads");
    if frames == samba.n_frames() {
        return Arc::new(samba);
    }
    let (k, v) = (samba.n_frames(), samba.n_vertices());
    let period = 2 * (k - 1);
    let mut positions = Vec::with_capacity(frames * v);
    for j in 0..frames {
        let p = j % period;
        positions.extend_from_slice(samba.frame(if p < k { p } else { period - p }));
    }
    let seq = MeshSequence::with_connectivity(
        samba.connectivity().clone(),
        frames,
        positions,
        None,
        SequenceOptions::default(),
    )
    .expect("a valid ping-pong sequence");
    Arc::new(seq)
}

/// The lowest 3% of `frame` lifted by 10% of its height, the top 10% held.
fn handles(frame: &[Vec3]) -> Vec<(u32, Vec3)> {
    let mut by_height: Vec<u32> = (0..frame.len() as u32).collect();
    by_height.sort_by(|&a, &b| frame[a as usize][1].total_cmp(&frame[b as usize][1]));
    let height =
        frame[by_height[by_height.len() - 1] as usize][1] - frame[by_height[0] as usize][1];
    let (n_low, n_top) = (frame.len() * 3 / 100, frame.len() / 10);
    let low = by_height[..n_low].iter().map(|&i| {
        let p = frame[i as usize];
        (i, [p[0], p[1] + 0.1 * height, p[2]])
    });
    let top = by_height[frame.len() - n_top..]
        .iter()
        .map(|&i| (i, frame[i as usize]));
    low.chain(top).collect()
}

/// `(VmRSS, VmHWM)` of this process in MiB.
fn memory() -> (f64, f64) {
    let status = std::fs::read_to_string("/proc/self/status").expect("/proc/self/status");
    let field = |name: &str| {
        status
            .lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kb| kb.parse::<f64>().ok())
            .map_or(f64::NAN, |kb| kb / 1024.0)
    };
    (field("VmRSS:"), field("VmHWM:"))
}

/// Runs case `i` in this process: prints `seconds peak_mib iterations`.
fn run_case(i: usize) {
    let case = CASES[i];
    let seq = sequence(case.frames);
    let (k0, k1) = case.window;
    let key = (k0 + k1) / 2;
    let mut options = ArapOptions::default();
    if let Some(n) = case.iterations {
        options = ArapOptions {
            max_iterations: n,
            tolerance: Some(0.0),
            objective_tolerance: Some(0.0),
            ..options
        };
    }
    let key_frame = KeyFrame::Handles {
        frame: key,
        handles: handles(seq.frame(key)),
        method: Default::default(),
    };
    // Reset the peak to the current resident size (the loaded sequence).
    std::fs::write("/proc/self/clear_refs", "5").expect("resetting VmHWM");
    let (base, _) = memory();
    let start = Instant::now();
    let mut session = match case.assembly {
        Assembly::Window => ArapSession::new(seq.clone(), options).unwrap(),
        Assembly::Whole => {
            let lap = Laplacian::new(seq.clone(), &LaplacianOptions::default()).unwrap();
            ArapSession::with_laplacian(&lap, options).unwrap()
        }
    };
    session.set_window(k0, k1).unwrap();
    session.add_key_frame(key_frame).unwrap();
    let stats = session.deform(None).unwrap();
    let seconds = start.elapsed().as_secs_f64();
    let (_, peak) = memory();
    println!(
        "{seconds} {} {}+{} {:.2}/{:.2}/{:.2}/{:.2}",
        peak - base,
        stats.key_frame_iterations,
        stats.iterations,
        stats.factor_seconds,
        stats.key_frame_seconds,
        stats.local_seconds,
        stats.global_seconds
    );
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

fn main() {
    if let Ok(i) = std::env::var(CASE_VAR) {
        run_case(i.parse().expect("a case number"));
        return;
    }
    if !data_dir().join("samba").is_dir() {
        eprintln!(
            "skipping: the shared data is not at {}",
            data_dir().display()
        );
        return;
    }
    let exe = std::env::current_exe().expect("the bench's own path");
    println!("nproc {}, load average at start: {}", num_cpus(), load());
    let mut rows = vec![None; CASES.len()];
    let only: Option<Vec<usize>> =
        std::env::args()
            .nth(1)
            .filter(|a| !a.starts_with('-'))
            .map(|a| {
                a.split(',')
                    .map(|i| i.parse().expect("case numbers"))
                    .collect()
            });
    for (i, case) in CASES.iter().enumerate() {
        if only.as_ref().is_some_and(|o| !o.contains(&i)) {
            continue;
        }
        let runs = if case.frames > 100 && case.assembly == Assembly::Whole {
            1
        } else {
            RUNS
        };
        let (mut seconds, mut peaks) = (Vec::new(), Vec::new());
        let (mut iterations, mut split) = (String::new(), String::new());
        for _ in 0..runs {
            let out = Command::new(&exe)
                .env(CASE_VAR, i.to_string())
                .output()
                .expect("the bench runs itself");
            assert!(
                out.status.success(),
                "{}: {}",
                case.name,
                String::from_utf8_lossy(&out.stderr)
            );
            let line = String::from_utf8_lossy(&out.stdout).trim().to_string();
            let f: Vec<&str> = line.split_whitespace().collect();
            seconds.push(f[0].parse::<f64>().unwrap());
            peaks.push(f[1].parse::<f64>().unwrap());
            iterations = f[2].to_string();
            split = f[3].to_string();
        }
        let row = (median(seconds), median(peaks));
        let label = match case.assembly {
            Assembly::Window => "window",
            Assembly::Whole => "whole",
        };
        println!(
            "{:<50} {label:>6}: {:>7.2} s, peak +{:>7.0} MiB, iterations {iterations}, \
             system/key frame/local/global {split} s (last run; {runs} runs)",
            case.name, row.0, row.1
        );
        rows[i] = Some(row);
    }
    let ratios = [
        (2, 0, "600 frames / 25 frames, window assembly"),
        (3, 1, "600 frames / 25 frames, whole operator "),
        (4, 5, "paper scale, window / whole            "),
    ];
    for (a, b, what) in ratios {
        if let (Some(x), Some(y)) = (rows[a], rows[b]) {
            let (t, m): (f64, f64) = (x.0 / y.0, x.1 / y.1);
            println!("{what}: time {t:.2}x, peak memory {m:.2}x");
        }
    }
    println!("load average at end: {}", load());
}

fn num_cpus() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .unwrap_or_default()
        .trim()
        .to_string()
}
