//! `meshseq spectrum` on a small procedural sequence: the files hold the
//! library's eigenpairs exactly, the picture shows signed eigenfunctions,
//! and bad options are named.

mod common;

use std::sync::Arc;

use common::{Picture, arg, meshseq, meshseq_ok, small_bar};
use meshseq::{Laplacian, LaplacianOptions, Spectrum, SpectrumOptions};

#[test]
fn spectrum_writes_the_pairs_picture_and_report() {
    let tmp = tempfile::tempdir().unwrap();
    let seq_dir = tmp.path().join("bar");
    let seq = small_bar(&seq_dir);
    let out = tmp.path().join("out");
    let stdout = meshseq_ok(&[
        "spectrum",
        arg(&seq_dir),
        "--k",
        "8",
        "--beta",
        "2",
        "--out",
        arg(&out),
    ]);
    assert!(stdout.contains("8 eigenpairs"), "{stdout}");

    // The same computation through the library (the OBJ round trip is exact
    // to the printed digits, so compare with the sequence read back).
    let read = meshseq::io::read_obj_sequence(&seq_dir, None, Default::default()).unwrap();
    assert_eq!(read.n_vertices(), seq.n_vertices());
    let lap = Laplacian::new(
        Arc::new(read),
        &LaplacianOptions {
            beta: 2.0,
            ..Default::default()
        },
    )
    .unwrap();
    let s = Spectrum::new(
        &lap,
        &SpectrumOptions {
            k: 8,
            ..Default::default()
        },
        None,
    )
    .unwrap();

    let csv = std::fs::read_to_string(out.join("eigenvalues.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("index,eigenvalue,relative_residual"));
    let values: Vec<f64> = lines
        .map(|l| l.split(',').nth(1).unwrap().parse().unwrap())
        .collect();
    assert_eq!(values, s.eigenvalues());

    let mtx = std::fs::read_to_string(out.join("eigenvectors.mtx")).unwrap();
    let mut lines = mtx.lines();
    assert_eq!(
        lines.next(),
        Some("%%MatrixMarket matrix array real general")
    );
    let mut lines = lines.skip_while(|l| l.starts_with('%'));
    assert_eq!(lines.next(), Some(format!("{} 8", lap.n()).as_str()));
    let vectors: Vec<f64> = lines.map(|l| l.parse().unwrap()).collect();
    assert_eq!(vectors, s.eigenvectors());

    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["k"], 8);
    assert_eq!(report["kernel_dimension"], 1);
    assert_eq!(report["solves"], s.report().solves);
    assert!(report["max_residual"].as_f64().unwrap() <= 1e-10);
    assert!(report["seconds"]["factor"].as_f64().unwrap() >= 0.0);

    // Six eigenfunction rows (after the constant) by five frame columns,
    // each eigenfunction showing both signs somewhere.
    let pic = Picture::read(&out.join("harmonics.png"));
    let (cols, rows) = pic.tile_grid([232, 235, 240]);
    assert_eq!(
        (rows.len(), cols.len()),
        (6, 5),
        "rows {rows:?} cols {cols:?}"
    );
    for &row in &rows {
        let tiles: Vec<[u8; 3]> = cols.iter().flat_map(|&c| pic.tile(c, row)).collect();
        let red = tiles.iter().any(|p| u16::from(p[0]) > u16::from(p[2]) + 40);
        let blue = tiles.iter().any(|p| u16::from(p[2]) > u16::from(p[0]) + 40);
        assert!(red && blue, "row at {row:?} lacks a sign");
    }
}

#[test]
fn spectrum_names_bad_options() {
    let tmp = tempfile::tempdir().unwrap();
    let seq_dir = tmp.path().join("bar");
    small_bar(&seq_dir);
    let out = tmp.path().join("out");
    for (extra, want) in [
        (vec!["--k", "0"], "k must be >= 1"),
        (
            vec!["--k", "4", "--sigma", "0.5"],
            "sigma must be finite and < 0",
        ),
        (vec!["--k", "4", "--tolerance", "2"], "tolerance must be"),
        (vec!["--k", "240"], "must be < n"),
    ] {
        let mut args = vec!["spectrum", arg(&seq_dir), "--out", arg(&out)];
        args.extend(extra.iter().copied());
        let r = meshseq(&args);
        let stderr = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(1), "{extra:?}: {stderr}");
        assert!(stderr.contains(want), "{extra:?}: {stderr}");
        assert!(!out.exists(), "nothing is written on failure");
    }
}

#[test]
fn filter_writes_the_low_passed_positions() {
    let tmp = tempfile::tempdir().unwrap();
    let seq_dir = tmp.path().join("bar");
    small_bar(&seq_dir);
    let out = tmp.path().join("out");
    let stdout = meshseq_ok(&[
        "filter",
        arg(&seq_dir),
        "--k",
        "10",
        "--cutoff",
        "5",
        "--out",
        arg(&out),
    ]);
    assert!(stdout.contains("kept"), "{stdout}");
    let read =
        Arc::new(meshseq::io::read_obj_sequence(&seq_dir, None, Default::default()).unwrap());
    let lap = Laplacian::new(read.clone(), &LaplacianOptions::default()).unwrap();
    let s = Spectrum::new(
        &lap,
        &SpectrumOptions {
            k: 10,
            ..Default::default()
        },
        None,
    )
    .unwrap();
    let n = lap.n();
    let mut x = vec![0.0; 3 * n];
    for (u, p) in read.positions().iter().enumerate() {
        for c in 0..3 {
            x[c * n + u] = p[c];
        }
    }
    let gain: Vec<f64> = s
        .eigenvalues()
        .iter()
        .map(|&l| f64::from(u8::from(l <= 5.0)))
        .collect();
    assert!(
        gain.contains(&0.0) && gain.contains(&1.0),
        "{:?}",
        s.eigenvalues()
    );
    let y = s.filter(&x, 3, &gain).unwrap();
    let filtered = meshseq::io::read_obj_sequence(&out, None, Default::default()).unwrap();
    for (u, p) in filtered.positions().iter().enumerate() {
        for c in 0..3 {
            assert_eq!(p[c], y[c * n + u], "unknown {u} coordinate {c}");
        }
    }
    for f in ["filtered.glb", "contact-sheet.png", "report.json"] {
        assert!(out.join(f).is_file(), "{f}");
    }
}
