//! `--weighting` on `laplacian` and `edit`: the files agree with the library.

mod common;

use std::sync::Arc;

use common::{arg, meshseq, meshseq_ok, small_bar};
use meshseq::arap::{ArapOptions, ArapSession, KeyFrame};
use meshseq::{Laplacian, LaplacianOptions, Weighting};

/// The entries of a Matrix Market coordinate file, 0-based, and its declared count.
fn coordinate_entries(path: &std::path::Path) -> (usize, Vec<(usize, usize, f64)>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines().skip_while(|l| l.starts_with('%'));
    let size: Vec<usize> = lines
        .next()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let entries = lines
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (
                f[0].parse::<usize>().unwrap() - 1,
                f[1].parse::<usize>().unwrap() - 1,
                f[2].parse().unwrap(),
            )
        })
        .collect();
    (size[2], entries)
}

#[test]
fn laplacian_writes_the_uniform_and_gaussian_operators() {
    let tmp = tempfile::tempdir().unwrap();
    let seq_dir = tmp.path().join("bar");
    let seq = Arc::new(small_bar(&seq_dir));
    let v = seq.n_vertices();
    let out = tmp.path().join("u.mtx");
    meshseq_ok(&[
        "laplacian",
        arg(&seq_dir),
        "--beta",
        "1",
        "--weighting",
        "uniform",
        "--out",
        arg(&out),
    ]);
    let (_, entries) = coordinate_entries(&out);
    // Off-diagonal entries (lower triangle) are all 1.
    assert!(
        entries
            .iter()
            .filter(|e| e.0 != e.1)
            .all(|&(_, _, x)| x == 1.0)
    );
    let mass = std::fs::read_to_string(tmp.path().join("u.mass.mtx")).unwrap();
    assert!(
        mass.lines()
            .skip_while(|l| l.starts_with('%'))
            .skip(1)
            .all(|l| l.trim().parse::<f64>().unwrap() == 1.0)
    );

    let out = tmp.path().join("g.mtx");
    let stdout = meshseq_ok(&[
        "laplacian",
        arg(&seq_dir),
        "--beta",
        "1",
        "--weighting",
        "uniform-gaussian-time",
        "--sigma",
        "0.5",
        "--radius",
        "3",
        "--out",
        arg(&out),
    ]);
    let lap = Laplacian::new(
        seq.clone(),
        &LaplacianOptions {
            weighting: Weighting::UniformGaussianTime {
                sigma: 0.5,
                radius: 3,
            },
            ..LaplacianOptions::default()
        },
    )
    .unwrap();
    let w = lap.stiffness();
    let (declared, entries) = coordinate_entries(&out);
    assert_eq!(declared, (w.nnz() + w.n()) / 2, "{stdout}");
    assert_eq!(entries.len(), declared);
    for &(r, c, x) in &entries {
        assert_eq!(x.to_bits(), w.get(r, c).to_bits(), "({r}, {c})");
        if r / v != c / v {
            let d = (r / v - c / v) as f64;
            assert_eq!(x, (-d * d / 0.5).exp(), "offset {d}");
        }
    }
    // Frames 3 apart are joined, 4 apart not.
    assert!(entries.iter().any(|e| e.0 / v == e.1 / v + 3));
    assert!(!entries.iter().any(|e| e.0 / v == e.1 / v + 4));
    let header = std::fs::read_to_string(&out).unwrap();
    assert!(
        header.contains("weighting = uniform-gaussian-time sigma=0.5 radius=3"),
        "{}",
        header.lines().take(4).collect::<Vec<_>>().join("\n")
    );
}

#[test]
fn sigma_and_radius_belong_to_the_gaussian_weighting() {
    let tmp = tempfile::tempdir().unwrap();
    let seq_dir = tmp.path().join("bar");
    small_bar(&seq_dir);
    let out = tmp.path().join("x.mtx");
    let base = [
        "laplacian",
        arg(&seq_dir),
        "--beta",
        "1",
        "--out",
        arg(&out),
    ];
    for (extra, needle) in [
        (&["--sigma", "2"][..], "--sigma applies only to --weighting"),
        (
            &["--weighting", "uniform", "--radius", "2"][..],
            "--radius applies only",
        ),
        (
            &["--weighting", "uniform-gaussian-time", "--radius", "0"][..],
            "radius",
        ),
        (
            &["--weighting", "uniform-gaussian-time", "--sigma", "-1"][..],
            "sigma",
        ),
        (&["--weighting", "cotangent"][..], "cotangent"),
    ] {
        let args: Vec<&str> = base.iter().copied().chain(extra.iter().copied()).collect();
        let run = meshseq(&args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(stderr.contains(needle), "{extra:?}: {stderr}");
        assert!(!out.exists(), "{extra:?} wrote output");
    }
}

#[test]
fn edit_uses_the_weighting() {
    let tmp = tempfile::tempdir().unwrap();
    let seq_dir = tmp.path().join("bar");
    let seq = small_bar(&seq_dir);
    let v = seq.n_vertices();
    let top = seq.frame(2)[v - 1];
    let edit = serde_json::json!({
        "key_frames": [ { "frame": 2, "handles": [ { "vertex": v - 1, "target": [top[0] + 0.3, top[1], top[2]] } ] } ],
    });
    let edit_path = tmp.path().join("e.json");
    std::fs::write(&edit_path, edit.to_string()).unwrap();
    let run = |name: &str, extra: &[&str]| {
        let out = tmp.path().join(name);
        let mut args = vec![
            "edit",
            arg(&seq_dir),
            "--edit",
            arg(&edit_path),
            "--out",
            arg(&out),
        ];
        args.extend(extra);
        meshseq_ok(&args);
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap())
                .unwrap();
        let frame1 = meshseq::io::read_obj(&out.join("frame-001.obj"))
            .unwrap()
            .positions;
        (report, frame1)
    };
    let (dec, dec_frame) = run("dec", &[]);
    assert_eq!(dec["options"]["weighting"], "dec");
    let (gauss, gauss_frame) = run(
        "gauss",
        &["--weighting", "uniform-gaussian-time", "--sigma", "1.5"],
    );
    assert_eq!(
        gauss["options"]["weighting"],
        "uniform-gaussian-time sigma=1.5 radius=2"
    );
    assert_ne!(dec_frame, gauss_frame);
    // The same edit through the library gives the same frames, bit for bit.
    let seq = Arc::new(seq);
    for (weighting, frame) in [
        (Weighting::Dec, &dec_frame),
        (
            Weighting::UniformGaussianTime {
                sigma: 1.5,
                radius: 2,
            },
            &gauss_frame,
        ),
    ] {
        let mut s = ArapSession::new(
            seq.clone(),
            ArapOptions {
                weighting,
                ..ArapOptions::default()
            },
        )
        .unwrap();
        s.set_key_frames(vec![KeyFrame::Handles {
            frame: 2,
            handles: vec![(v as u32 - 1, [top[0] + 0.3, top[1], top[2]])],
        }])
        .unwrap();
        s.deform(None).unwrap();
        assert_eq!(s.frame(1), &frame[..], "{weighting:?}");
    }
}
