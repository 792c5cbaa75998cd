//! Convergence of the space-time ARAP iteration, plain against Anderson
//! accelerated (`cargo bench -p meshseq-cli --bench convergence`; the shared
//! data must be at `../shared/data` or `$MESHSEQ_DATA_DIR`).
//!
//! Each case is one space-time edit with a whole edited key frame (so only
//! the space-time iteration runs), solved twice with both stopping rules off
//! and an iteration limit: plain local/global (`anderson: 0`) and accelerated
//! (the default history). The converged objective `O*` is the lower of the
//! two runs' last objectives; printed for each run are the iterations and
//! the seconds (from the first iteration's report, so without the
//! factorisation) until the penalised objective is within `1e-6 |O*|` of
//! `O*` (when `O*` is zero to rounding, as for a rigid motion: within
//! `1e-12` of the starting objective), and the ratios.
//!
//! The cases:
//! * the paper's Fig. 4 edit (`meshseq compare-weights`, DEC weights): a 30°
//!   turn and a shift of a whole frame of the uneven bar;
//! * a 45° turn of an extremity of a key frame of samba and of horse-gallop:
//!   the 8% of the vertices nearest the vertex of largest `x` rotated about
//!   the `z` axis through the one of them farthest from that vertex, the 30%
//!   farthest from it held, solved as a static ARAP edit (to 1e-8 of the
//!   diagonal) and given as the key frame of a 5-frame window;
//! * the rigid-motion test of `tests/arap.rs`: a key frame of the 5-frame
//!   bar turned by 0.5 rad and shifted, time free, window ends not anchored.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use meshseq::geometry::{Vec3, norm, sub};
use meshseq::{
    ArapOptions, ArapSession, BarShape, FrameEditOptions, FrameEditor, KeyFrame, MeshSequence,
    SequenceOptions, TimeMode, Weighting,
};
use meshseq_cli::experiments::weighting_comparison::WeightingComparison;

/// Relative distance to the converged objective that counts as reaching it.
const REACHED: f64 = 1e-6;

fn load(name: &str) -> Option<Arc<MeshSequence>> {
    let dir = std::env::var_os("MESHSEQ_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data"))
        .join(name);
    if !dir.is_dir() {
        eprintln!("skipping {name}: {} not found", dir.display());
        return None;
    }
    let seq = meshseq::io::read_obj_sequence(&dir, None, SequenceOptions::default()).ok()?;
    Some(Arc::new(seq))
}

/// One edit to converge.
struct Case {
    name: String,
    seq: Arc<MeshSequence>,
    window: (usize, usize),
    key: KeyFrame,
    options: ArapOptions,
}

/// The objective after each iteration and the seconds since the report of
/// iteration 0.
struct Trace {
    objective: Vec<f64>,
    seconds: Vec<f64>,
}

fn trace(case: &Case, anderson: usize, max_iterations: usize) -> Trace {
    let options = ArapOptions {
        anderson,
        tolerance: Some(0.0),
        objective_tolerance: Some(0.0),
        max_iterations,
        ..case.options
    };
    let mut s = ArapSession::new(case.seq.clone(), options).expect("session");
    s.set_window(case.window.0, case.window.1).expect("window");
    s.set_key_frames(vec![case.key.clone()]).expect("key frame");
    let mut out = Trace {
        objective: Vec::new(),
        seconds: Vec::new(),
    };
    let mut start = None;
    let mut record = |p: meshseq::Progress| {
        let now = Instant::now();
        let t0 = *start.get_or_insert(now);
        out.objective.push(p.objective);
        out.seconds.push((now - t0).as_secs_f64());
        true
    };
    s.deform(Some(&mut record)).expect("deform");
    out
}

/// First iteration whose objective is within `slack` of `target`.
fn reached(t: &Trace, target: f64, slack: f64) -> Option<usize> {
    t.objective.iter().position(|&o| o <= target + slack)
}

fn report(case: &Case, plain_limit: usize, accelerated_limit: usize) {
    let plain = trace(case, 0, plain_limit);
    let accelerated = trace(case, meshseq::DEFAULT_ANDERSON_HISTORY, accelerated_limit);
    let last = |t: &Trace| *t.objective.last().expect("reported");
    let target = last(&plain).min(last(&accelerated));
    // Relative to the converged objective, or, when that is zero to
    // rounding (a rigid motion), to a millionth of the starting one.
    let start = plain.objective[0].max(accelerated.objective[0]);
    let slack = REACHED * target.abs().max(REACHED * start);
    println!(
        "{}: {} vertices, frames {}..{}; converged objective {target:.9e} (the plain iteration \
         ends {:.3e} above it after {plain_limit} iterations, the accelerated {:.3e} after \
         {accelerated_limit}); reached when within {slack:.3e}",
        case.name,
        case.seq.n_vertices(),
        case.window.0,
        case.window.1,
        last(&plain) - target,
        last(&accelerated) - target
    );
    let describe = |label: &str, t: &Trace| match reached(t, target, slack) {
        Some(i) => {
            println!(
                "  {label}: {i} iterations, {:.3} s ({:.2} ms per iteration)",
                t.seconds[i],
                1e3 * t.seconds[i] / i.max(1) as f64
            );
            Some((i, t.seconds[i]))
        }
        None => {
            println!(
                "  {label}: not within {REACHED:e} after {} iterations",
                t.objective.len() - 1
            );
            None
        }
    };
    let p = describe("plain", &plain);
    let a = describe("accelerated", &accelerated);
    if let (Some((pi, ps)), Some((ai, as_))) = (p, a) {
        println!(
            "  accelerated / plain: {:.1}x fewer iterations, {:.1}x less time",
            pi as f64 / ai.max(1) as f64,
            ps / as_.max(1e-9)
        );
    }
}

/// The extremity edit of a key frame of a capture (see the module docs).
fn extremity_case(name: &str, key: usize) -> Option<Case> {
    let seq = load(name)?;
    let frame = seq.frame(key);
    let n = frame.len();
    let tip = (0..n)
        .max_by(|&a, &b| frame[a][0].total_cmp(&frame[b][0]))
        .expect("vertices");
    let mut by_distance: Vec<usize> = (0..n).collect();
    by_distance.sort_by(|&a, &b| {
        norm(sub(frame[a], frame[tip])).total_cmp(&norm(sub(frame[b], frame[tip])))
    });
    let limb = &by_distance[..n * 8 / 100];
    let held = &by_distance[n - n * 30 / 100..];
    let pivot = frame[*limb.last().expect("limb")];
    let (sin, cos) = 45f64.to_radians().sin_cos();
    let turn = |p: Vec3| -> Vec3 {
        let (x, y) = (p[0] - pivot[0], p[1] - pivot[1]);
        [
            pivot[0] + cos * x - sin * y,
            pivot[1] + sin * x + cos * y,
            p[2],
        ]
    };
    let handles: Vec<(u32, Vec3)> = limb
        .iter()
        .map(|&i| (i as u32, turn(frame[i])))
        .chain(held.iter().map(|&i| (i as u32, frame[i])))
        .collect();
    let editor_options = FrameEditOptions {
        tolerance: Some(1e-8 * seq.bounding_box_diagonal()),
        max_iterations: 5000,
        ..FrameEditOptions::default()
    };
    let vertices: Vec<u32> = handles.iter().map(|h| h.0).collect();
    let targets: Vec<Vec3> = handles.iter().map(|h| h.1).collect();
    let editor = FrameEditor::new(seq.connectivity(), frame, None, &vertices, &editor_options)
        .expect("key-frame editor");
    let (positions, _) = editor.deform(&targets, None).expect("key-frame edit");
    Some(Case {
        name: format!("{name}: 45° turn of an extremity of frame {key}"),
        seq,
        window: (key - 2, key + 2),
        key: KeyFrame::Frame {
            frame: key,
            positions,
        },
        options: ArapOptions::default(),
    })
}

fn main() {
    let fig4 = WeightingComparison::default();
    let seq = Arc::new(fig4.sequence().expect("bar"));
    let fig4_case = Case {
        name: "Fig. 4 edit (compare-weights, DEC)".into(),
        window: (0, seq.n_frames() - 1),
        key: fig4.key_frame(&seq),
        options: fig4.options(&seq, Weighting::Dec),
        seq,
    };
    report(&fig4_case, 3000, 600);

    let bar = Arc::new(BarShape::default().static_sequence(5).expect("bar"));
    let (sin, cos) = 0.5f64.sin_cos();
    let moved = bar
        .frame(2)
        .iter()
        .map(|p| {
            [
                cos * p[0] - sin * p[1] + 0.2,
                sin * p[0] + cos * p[1] - 0.1,
                p[2] + 0.3,
            ]
        })
        .collect();
    let rigid_case = Case {
        name: "rigid motion of a key frame (time free)".into(),
        window: (0, 4),
        key: KeyFrame::Frame {
            frame: 2,
            positions: moved,
        },
        options: ArapOptions {
            anchor_window_ends: false,
            time: TimeMode::Free,
            ..ArapOptions::default()
        },
        seq: bar,
    };
    report(&rigid_case, 3000, 600);

    for (name, key) in [("samba", 12), ("horse-gallop", 24)] {
        if let Some(case) = extremity_case(name, key) {
            report(&case, 2000, 300);
        }
    }
}
