//! Interactive drag loop (`cargo bench --bench drag`; the shared data must be
//! at `../shared/data` or `$MESHSEQ_DATA_DIR`).
//!
//! One session per path on a 9-frame window around a key frame, whole mesh,
//! default options: in the key frame the 3% lowest vertices are dragged up
//! to 10% of the frame's height (and sideways by half that) in 12 equal
//! steps while the top 10% are held. Two paths, measured in the same run:
//!
//! * *rebuild*: every step gives the key frame's handles again
//!   ([`ArapSession::add_key_frame`]) and deforms cold (`warm_start` off), so
//!   the key frame's static system is refactorised and both stages start
//!   from the rest points with `R = I`;
//! * *drag*: the handles are given once, then every step moves their targets
//!   ([`ArapSession::set_key_frame_targets`]) and deforms warm;
//! * *drag, plain*: the same with the Anderson acceleration off
//!   (`anderson: 0`), the local/global iteration of the previous release.
//!
//! Printed: per-step `deform` seconds after the first (median, worst), their
//! ratio, the iterations, and how far each drag step's result is from the
//! rebuild path's (a cold solve of the same targets), relative to the
//! stopping tolerance, and at a few steps how far each path's result is from
//! the converged solution (a cold solve to 1e-6 of the diagonal).

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use meshseq::geometry::{Vec3, norm, sub};
use meshseq::{
    ArapOptions, ArapSession, DEFAULT_RELATIVE_TOLERANCE, KeyFrame, Laplacian, LaplacianOptions,
    MeshSequence, SequenceOptions,
};

const STEPS: usize = 12;

fn load(name: &str) -> Option<Arc<MeshSequence>> {
    let dir = std::env::var_os("MESHSEQ_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"))
        .join(name);
    if !dir.is_dir() {
        eprintln!("skipping {name}: {} not found", dir.display());
        return None;
    }
    let seq = meshseq::io::read_obj_sequence(&dir, None, SequenceOptions::default()).ok()?;
    Some(Arc::new(seq))
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

/// The handles of the drag and their targets after `step` of [`STEPS`]:
/// the lowest 3% of the key frame's vertices moved by `step / STEPS` of
/// (5%, 10%, 0) of the frame's height, the top 10% at rest.
fn drag_handles(frame: &[Vec3], step: usize) -> Vec<(u32, Vec3)> {
    let mut by_height: Vec<u32> = (0..frame.len() as u32).collect();
    by_height.sort_by(|&a, &b| frame[a as usize][1].total_cmp(&frame[b as usize][1]));
    let height =
        frame[by_height[by_height.len() - 1] as usize][1] - frame[by_height[0] as usize][1];
    let n_low = frame.len() * 3 / 100;
    let n_top = frame.len() / 10;
    let f = step as f64 / STEPS as f64;
    let low = by_height[..n_low].iter().map(|&i| {
        let p = frame[i as usize];
        (i, [p[0] + 0.05 * height * f, p[1] + 0.1 * height * f, p[2]])
    });
    let top = by_height[frame.len() - n_top..]
        .iter()
        .map(|&i| (i, frame[i as usize]));
    low.chain(top).collect()
}

struct Run {
    /// Seconds of each step's deform (step 1 first).
    seconds: Vec<f64>,
    /// (key-frame, space-time) iterations of each step.
    iterations: Vec<(usize, usize)>,
    /// Each step's result, `K x V` points.
    results: Vec<Vec<Vec3>>,
}

fn run(lap: &Laplacian, window: (usize, usize), key: usize, drag: bool, anderson: usize) -> Run {
    let options = ArapOptions {
        warm_start: drag,
        anderson,
        ..ArapOptions::default()
    };
    let mut s = ArapSession::with_laplacian(lap, options).expect("session");
    s.set_window(window.0, window.1).expect("window");
    let rest = lap.sequence().frame(key).to_vec();
    let mut out = Run {
        seconds: Vec::new(),
        iterations: Vec::new(),
        results: Vec::new(),
    };
    for step in 1..=STEPS {
        let handles = drag_handles(&rest, step);
        if drag && step > 1 {
            let targets: Vec<Vec3> = handles.iter().map(|h| h.1).collect();
            s.set_key_frame_targets(key, &targets).expect("targets");
        } else {
            s.add_key_frame(KeyFrame::Handles {
                frame: key,
                handles,
                method: Default::default(),
            })
            .expect("key frame");
        }
        let t = Instant::now();
        let st = s.deform(None).expect("deform");
        out.seconds.push(t.elapsed().as_secs_f64());
        out.iterations
            .push((st.key_frame_iterations, st.iterations));
        out.results.push(s.positions().to_vec());
    }
    out
}

/// Steps at which each path is also compared with a converged solve.
const CHECKED_STEPS: [usize; 3] = [4, 8, 12];

/// The targets of `step` solved cold to 1e-6 of the diagonal (objective rule
/// off): what every path's stopped result approximates.
fn converged(lap: &Laplacian, window: (usize, usize), key: usize, step: usize) -> Vec<Vec3> {
    let options = ArapOptions {
        warm_start: false,
        tolerance: Some(1e-6 * lap.sequence().bounding_box_diagonal()),
        objective_tolerance: Some(0.0),
        max_iterations: 5000,
        ..ArapOptions::default()
    };
    let mut s = ArapSession::with_laplacian(lap, options).expect("session");
    s.set_window(window.0, window.1).expect("window");
    let rest = lap.sequence().frame(key).to_vec();
    s.add_key_frame(KeyFrame::Handles {
        frame: key,
        handles: drag_handles(&rest, step),
        method: Default::default(),
    })
    .expect("key frame");
    let st = s.deform(None).expect("deform");
    assert!(
        st.converged,
        "the converged solve of step {step} did not converge"
    );
    s.positions().to_vec()
}

fn largest_distance(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| norm(sub(*p, *q)))
        .fold(0.0, f64::max)
}

fn bench(name: &str, window: (usize, usize), key: usize) {
    let Some(seq) = load(name) else { return };
    let lap = Laplacian::new(seq.clone(), &LaplacianOptions::default()).expect("operator");
    let tolerance = DEFAULT_RELATIVE_TOLERANCE * seq.bounding_box_diagonal();
    let m = meshseq::DEFAULT_ANDERSON_HISTORY;
    let old = run(&lap, window, key, false, m);
    let new = run(&lap, window, key, true, m);
    let plain = run(&lap, window, key, true, 0);
    let describe = |label: &str, r: &Run| {
        let later = r.seconds[1..].to_vec();
        let worst = later.iter().copied().fold(0.0, f64::max);
        let med = median(later);
        let its: Vec<String> = r
            .iterations
            .iter()
            .map(|(k, t)| format!("{k}+{t}"))
            .collect();
        println!(
            "  {label}: first deform {:.3} s; steps 2..{STEPS}: median {:.3} s, worst {:.3} s; \
             iterations (key frame + space-time) per step: {}",
            r.seconds[0],
            med,
            worst,
            its.join(" ")
        );
        (med, worst)
    };
    println!(
        "{name}: frames {}..{} (key {key}), whole mesh ({} vertices), {STEPS} drag steps",
        window.0,
        window.1,
        seq.n_vertices()
    );
    let (old_med, old_worst) = describe("rebuild + cold", &old);
    let (new_med, new_worst) = describe("set targets + warm", &new);
    let (plain_med, _) = describe("set targets + warm, plain iteration", &plain);
    let accuracy = |r: &Run| {
        r.results
            .iter()
            .zip(&old.results)
            .map(|(a, b)| largest_distance(a, b) / tolerance)
            .fold(0.0, f64::max)
    };
    println!(
        "  median ratio plain / accelerated drag {:.2}x; largest distance from the cold \
         accelerated result: accelerated drag {:.2}, plain drag {:.2} tolerances",
        plain_med / new_med,
        accuracy(&new),
        accuracy(&plain)
    );
    let distance: Vec<f64> = old
        .results
        .iter()
        .zip(&new.results)
        .map(|(a, b)| largest_distance(a, b) / tolerance)
        .collect();
    let steps: Vec<String> = distance.iter().map(|d| format!("{d:.2}")).collect();
    println!(
        "  median ratio rebuild / drag {:.1}x, worst ratio {:.1}x; largest distance of a drag \
         step's result from the cold one, in units of the tolerance ({tolerance:.2e}): {}",
        old_med / new_med,
        old_worst / new_worst,
        steps.join(" ")
    );
    let references: Vec<Vec<Vec3>> = CHECKED_STEPS
        .iter()
        .map(|&step| converged(&lap, window, key, step))
        .collect();
    for (label, r) in [
        ("rebuild + cold", &old),
        ("set targets + warm", &new),
        ("set targets + warm, plain", &plain),
    ] {
        let d: Vec<String> = CHECKED_STEPS
            .iter()
            .zip(&references)
            .map(|(&step, reference)| {
                format!(
                    "{:.2}",
                    largest_distance(&r.results[step - 1], reference) / tolerance
                )
            })
            .collect();
        println!(
            "  {label}: largest distance from the converged solution at steps {CHECKED_STEPS:?}, \
             in tolerances: {}",
            d.join(" ")
        );
    }
}

fn main() {
    bench("samba", (6, 14), 10);
    bench("horse-gallop", (20, 28), 24);
}
