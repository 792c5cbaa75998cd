//! SR-ARAP key frames (Levi & Gotsman 2015): the rotation-smoothness term
//! on a bar, and the enclosed volume of an edited closed shared sequence.

mod common;

use std::sync::Arc;

use meshseq::BarShape;
use meshseq::geometry::{Vec3, cross, dot, norm, sub};
use meshseq::{ArapOptions, ArapSession, FrameEditOptions, FrameEditor, KeyFrame, KeyFrameMethod};
use meshseq::{ErrorKind, MeshSequence};

/// A bar frame, its bottom 15% fixed and its top 15% moved by `shift` in x.
fn bar_edit(shift: f64) -> (Arc<MeshSequence>, Vec<u32>, Vec<Vec3>) {
    let seq = Arc::new(BarShape::default().static_sequence(2).unwrap());
    let rest = seq.frame(0);
    let mut handles = Vec::new();
    let mut targets = Vec::new();
    for (i, p) in rest.iter().enumerate() {
        if p[1] < 0.15 {
            handles.push(i as u32);
            targets.push(*p);
        } else if p[1] > 0.85 {
            handles.push(i as u32);
            targets.push([p[0] + shift, p[1], p[2]]);
        }
    }
    (seq, handles, targets)
}

fn static_edit(
    seq: &Arc<MeshSequence>,
    handles: &[u32],
    targets: &[Vec3],
    method: KeyFrameMethod,
) -> meshseq::Result<Vec<Vec3>> {
    let options = FrameEditOptions {
        method,
        max_iterations: 30,
        tolerance: Some(0.0),
        ..FrameEditOptions::default()
    };
    let editor = FrameEditor::new(seq.connectivity(), seq.frame(0), None, handles, &options)?;
    Ok(editor.deform(targets, None)?.0)
}

fn max_distance(a: &[Vec3], b: &[Vec3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| norm(sub(*p, *q)))
        .fold(0.0, f64::max)
}

#[test]
fn alpha_zero_gives_exactly_the_arap_result() {
    let (seq, handles, targets) = bar_edit(0.4);
    let arap = static_edit(&seq, &handles, &targets, KeyFrameMethod::Arap).unwrap();
    let zero = static_edit(
        &seq,
        &handles,
        &targets,
        KeyFrameMethod::SrArap { alpha: 0.0 },
    )
    .unwrap();
    assert!(max_distance(&arap, seq.frame(0)) > 0.1, "the edit moves");
    assert!(arap == zero, "alpha = 0 must be ARAP bit for bit");
}

#[test]
fn sr_arap_changes_the_edit_and_does_not_depend_on_the_thread_count() {
    let (seq, handles, targets) = bar_edit(0.4);
    let arap = static_edit(&seq, &handles, &targets, KeyFrameMethod::Arap).unwrap();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| static_edit(&seq, &handles, &targets, KeyFrameMethod::sr_arap()))
            .unwrap()
    };
    let one = run(1);
    let three = run(3);
    assert!(one == three, "SR-ARAP result depends on the thread count");
    let diff = max_distance(&one, &arap);
    println!("max |SR-ARAP - ARAP| = {diff:.3e} (bar height 1)");
    assert!(diff > 1e-3, "the smoothness term must change the edit");
}

#[test]
fn a_null_edit_stays_at_rest() {
    let (seq, handles, _) = bar_edit(0.0);
    let rest: Vec<Vec3> = handles.iter().map(|&i| seq.frame(0)[i as usize]).collect();
    for alpha in [0.02, 1.0] {
        let out = static_edit(&seq, &handles, &rest, KeyFrameMethod::SrArap { alpha }).unwrap();
        let d = max_distance(&out, seq.frame(0));
        assert!(d <= 1e-12, "alpha {alpha}: a null edit moved by {d:e}");
    }
}

#[test]
fn a_negative_or_non_finite_alpha_is_refused() {
    let (seq, handles, targets) = bar_edit(0.4);
    for alpha in [-0.01, f64::NAN, f64::INFINITY] {
        let method = KeyFrameMethod::SrArap { alpha };
        let e = static_edit(&seq, &handles, &targets, method).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        assert!(e.message().contains("alpha"), "{}", e.message());
        let mut s = ArapSession::new(seq.clone(), ArapOptions::default()).unwrap();
        let e = s
            .add_key_frame(KeyFrame::Handles {
                frame: 0,
                handles: handles.iter().copied().zip(targets.clone()).collect(),
                method,
            })
            .unwrap_err();
        assert_eq!(e.kind(), ErrorKind::InvalidArgument);
        assert!(
            e.message().contains("key frame 0") && e.message().contains("alpha"),
            "{}",
            e.message()
        );
        assert!(s.key_frames().is_empty(), "nothing added");
    }
}

/// Enclosed volume of a closed triangle mesh (divergence theorem).
fn volume(seq: &MeshSequence, frame: &[Vec3]) -> f64 {
    seq.connectivity()
        .triangles()
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| frame[v as usize]);
            dot(a, cross(b, c)) / 6.0
        })
        .sum()
}

/// A limb lift on frame `key` of `seq`: the lowest vertex (smallest y) and
/// every vertex within 6% of the diagonal of it move by `lift` x diagonal
/// (mostly up); the vertices within 30% of the diagonal of the vertex
/// farthest from it stay.
fn limb_lift(seq: &MeshSequence, key: usize, lift: f64) -> Vec<(u32, Vec3)> {
    let p = seq.frame(key);
    let diag = seq.bounding_box_diagonal();
    let low = (0..p.len())
        .min_by(|&a, &b| p[a][1].total_cmp(&p[b][1]))
        .unwrap();
    let far = (0..p.len())
        .max_by(|&a, &b| norm(sub(p[a], p[low])).total_cmp(&norm(sub(p[b], p[low]))))
        .unwrap();
    let mut handles = Vec::new();
    for (i, q) in p.iter().enumerate() {
        if norm(sub(*q, p[low])) <= 0.06 * diag {
            let m = [0.25 * lift * diag, lift * diag, 0.375 * lift * diag];
            handles.push((i as u32, [q[0] + m[0], q[1] + m[1], q[2] + m[2]]));
        } else if norm(sub(*q, p[far])) <= 0.3 * diag {
            handles.push((i as u32, *q));
        }
    }
    handles
}

/// `|V' - V| / V` of frames `key - 2 ..= key + 2` after the lift, window
/// `[key - 3, key + 3]`.
fn volume_changes(
    seq: &Arc<MeshSequence>,
    key: usize,
    lift: f64,
    method: KeyFrameMethod,
) -> Vec<f64> {
    let mut s = ArapSession::new(seq.clone(), ArapOptions::default()).unwrap();
    s.set_window(key - 3, key + 3).unwrap();
    s.add_key_frame(KeyFrame::Handles {
        frame: key,
        handles: limb_lift(seq, key, lift),
        method,
    })
    .unwrap();
    s.deform(None).unwrap();
    (key - 2..=key + 2)
        .map(|k| {
            let v0 = volume(seq, seq.frame(k));
            ((volume(seq, s.frame(k)) - v0) / v0).abs()
        })
        .collect()
}

/// The paper's Fig. 2 claim, that SR-ARAP keeps the volume of a large edit
/// better than ARAP, on elastic-cow (closed): a hoof lifted by 0.4 of the
/// diagonal at frame 12, window [9, 15]. Measured (|V' - V| / V, frames
/// 10..=14): ARAP [1.05e-1, 4.73e-1, 1.16, 5.17e-1, 1.37e-1], SR-ARAP
/// [1.14e-1, 3.17e-1, 6.10e-1, 3.80e-1, 1.43e-1]: smaller on the key frame and
/// its next neighbours, slightly larger two frames away. It does not hold for
/// moderate edits: with a lift of 0.08 (key frame 1.40e-1 vs 2.15e-1) or on
/// samba (lifts 0.08–0.4), SR-ARAP changes the volume more, its stiffer
/// rotation field stretching the limb where ARAP bends it.
#[test]
fn sr_arap_keeps_the_volume_of_a_large_edit_better() {
    let Some(seq) = common::load("elastic-cow") else {
        return;
    };
    assert_eq!(seq.connectivity().n_boundary_edges(), 0, "closed mesh");
    let (key, lift) = (12, 0.4);
    let arap = volume_changes(&seq, key, lift, KeyFrameMethod::Arap);
    let sr = volume_changes(&seq, key, lift, KeyFrameMethod::sr_arap());
    println!(
        "|V' - V| / V of frames {}..={}: ARAP {}, SR-ARAP {}",
        key - 2,
        key + 2,
        sci(&arap),
        sci(&sr)
    );
    assert!(arap[2] > 0.1, "the edit must change the key frame's volume");
    for (k, (a, b)) in arap.iter().zip(&sr).enumerate().skip(1).take(3) {
        assert!(
            b < a,
            "frame {}: SR-ARAP {b:.3e} vs ARAP {a:.3e}",
            key - 2 + k
        );
    }
}

fn sci(x: &[f64]) -> String {
    let v: Vec<String> = x.iter().map(|v| format!("{v:.3e}")).collect();
    format!("[{}]", v.join(", "))
}
