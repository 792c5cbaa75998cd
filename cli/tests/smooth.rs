//! `meshseq smooth` end to end on a small noised procedural sequence: the
//! files it writes, the frames match the library's smoothing exactly, the
//! report's numbers, held frames, and `--degenerate` on a sequence with a
//! zero-area triangle.

mod common;

use std::sync::Arc;

use common::{arg, meshseq, meshseq_ok, write_sequence};
use meshseq::{
    BarShape, Held, Noise, NoiseModel, Restoration, SequenceOptions, SmoothingOptions, smooth,
};

fn noisy_bar() -> meshseq::MeshSequence {
    let clean = BarShape {
        n_around: 10,
        n_along: 8,
        ..Default::default()
    }
    .bending_sequence(4, 1.0)
    .unwrap();
    Noise {
        model: NoiseModel::Isotropic,
        level: 0.2,
        seed: 5,
    }
    .apply(&clean, SequenceOptions::default())
    .unwrap()
}

#[test]
fn smooth_writes_frames_pictures_and_a_report() {
    let tmp = tempfile::tempdir().unwrap();
    let (input, out) = (tmp.path().join("noisy"), tmp.path().join("out"));
    let seq = noisy_bar();
    write_sequence(&seq, &input);
    let stdout = meshseq_ok(&[
        "smooth",
        arg(&input),
        "--strength",
        "0.3",
        "--iterations",
        "2",
        "--restore-volume",
        "--hold-frames",
        "0",
        "--out",
        arg(&out),
    ]);
    assert!(stdout.contains("smoothed 4 frames"), "{stdout}");
    for f in [
        "frame-000.obj",
        "frame-003.obj",
        "edited.glb",
        "contact-sheet.png",
        "report.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // The frames are the library's result (OBJ round trip of the same positions).
    let read = meshseq::io::read_obj_sequence(&out, None, SequenceOptions::default()).unwrap();
    // The input as the tool read it (OBJ text), smoothed by the library.
    let input_seq =
        Arc::new(meshseq::io::read_obj_sequence(&input, None, SequenceOptions::default()).unwrap());
    let want = smooth(
        &input_seq,
        &SmoothingOptions {
            strength: 0.3,
            iterations: 2,
            restoration: Restoration::VolumeOrArea,
            ..Default::default()
        },
        &Held {
            vertices: &[],
            frames: &[0],
        },
    )
    .unwrap();
    let want_read = {
        let dir = tmp.path().join("want");
        write_sequence(&want.sequence, &dir);
        meshseq::io::read_obj_sequence(&dir, None, SequenceOptions::default()).unwrap()
    };
    assert_eq!(read.positions(), want_read.positions());
    // Frame 0 is held: unchanged.
    assert_eq!(read.frame(0), input_seq.frame(0));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let frames = report["frames_report"].as_array().unwrap();
    assert_eq!(frames.len(), 4);
    assert_eq!(frames[0]["rms_change"].as_f64(), Some(0.0));
    for f in &frames[1..] {
        assert!(f["rms_change"].as_f64().unwrap() > 0.0);
        // Volume restored (closed bar).
        assert!(f["relative_change"].as_f64().unwrap().abs() < 1e-9, "{f}");
    }
    assert_eq!(
        report["timings_seconds"]["steps"].as_array().unwrap().len(),
        2
    );
    assert_eq!(report["closed"], true);
}

#[test]
fn smooth_rejects_bad_arguments_and_honours_degenerate() {
    let tmp = tempfile::tempdir().unwrap();
    let input = tmp.path().join("seq");
    let seq = noisy_bar();
    // Collapse triangle 0 to a point in frame 2: a zero-area triangle.
    let mut p = seq.positions().to_vec();
    let v = seq.n_vertices();
    let t = seq.connectivity().triangles()[0];
    for &c in &t[1..] {
        p[2 * v + c as usize] = p[2 * v + t[0] as usize];
    }
    let bad = seq
        .with_positions(
            p,
            SequenceOptions {
                degenerate: meshseq::DegeneratePolicy::Skip,
            },
        )
        .unwrap();
    write_sequence(&bad, &input);
    let out = tmp.path().join("out");
    let base = [
        "smooth",
        arg(&input),
        "--strength",
        "0.1",
        "--out",
        arg(&out),
    ];
    let r = meshseq(&base);
    assert_eq!(r.status.code(), Some(1));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(err.contains("zero area"), "{err}");
    assert!(!out.exists(), "nothing written on failure");
    let mut skip = base.to_vec();
    skip.extend(["--degenerate", "skip"]);
    meshseq_ok(&skip);
    assert!(out.join("report.json").is_file());
    let r = meshseq(&[
        "smooth",
        arg(&input),
        "--strength",
        "-1",
        "--out",
        arg(&out),
    ]);
    assert_eq!(r.status.code(), Some(2));
    let r = meshseq(&[
        "smooth",
        arg(&input),
        "--strength",
        "0.1",
        "--hold-frames",
        "9",
        "--degenerate",
        "skip",
        "--out",
        arg(&out),
    ]);
    assert_eq!(r.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&r.stderr).contains("frame 9"));
}
