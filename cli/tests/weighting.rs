//! `--weighting` on `laplacian` and `edit`, and `meshseq compare-weights`
//! (the paper's Fig. 4): the files and numbers agree with the library.

mod common;

use std::sync::Arc;

use common::{Picture, TILE_BACKGROUND, arg, meshseq, meshseq_ok, run_edit, small_bar};
use meshseq::{ArapOptions, ArapSession, KeyFrame};
use meshseq::{Laplacian, LaplacianOptions, Weighting};
use meshseq_cli::experiments::weighting_comparison::WeightingComparison;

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
        let report = run_edit(&seq_dir, &edit_path, &out, extra);
        let frame1 = meshseq::io::read_obj(&out.join("frame-001.obj")).unwrap();
        (report, frame1.positions)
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
            method: Default::default(),
        }])
        .unwrap();
        s.deform(None).unwrap();
        assert_eq!(s.frame(1), &frame[..], "{weighting:?}");
    }
}

/// The distortion printed on the line of `label`.
fn printed(stdout: &str, label: &str) -> f64 {
    let line = stdout
        .lines()
        .find(|l| l.trim_start().starts_with(label))
        .unwrap_or_else(|| panic!("no line for {label} in\n{stdout}"));
    line.split("distortion")
        .nth(1)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn compare_weights_reproduces_fig4() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("cw");
    let stdout = meshseq_ok(&["compare-weights", "--out", arg(&out)]);
    let dec = printed(&stdout, "dec (beta=1)");
    let uniform = printed(&stdout, "uniform ");
    let gauss = printed(&stdout, "gaussian time (sigma=1, r=2)");
    assert!(dec < uniform && dec < gauss, "{stdout}");
    // The printed numbers are the library's experiment, rounded.
    let cmp = WeightingComparison::default();
    let seq = Arc::new(cmp.sequence().unwrap());
    for (w, shown) in WeightingComparison::weightings()
        .into_iter()
        .zip([dec, uniform, gauss])
    {
        let d = cmp.run(&seq, w).unwrap().distortion;
        assert!((d - shown).abs() <= 0.5e-5, "{w:?}: {d} printed as {shown}");
    }
    // One picture: a rest row and a row per weighting, a column per frame.
    let pic = Picture::read(&out.join("compare-weights.png"));
    let (cols, rows) = pic.tile_grid(TILE_BACKGROUND);
    assert_eq!(
        (cols.len(), rows.len()),
        (cmp.n_frames, 4),
        "{cols:?} {rows:?}"
    );
    // Red marks stretched triangles: the uniform rows have far more than DEC's.
    let red = |row: usize| {
        cols.iter()
            .flat_map(|&c| pic.tile(c, rows[row]))
            .filter(|p| p[0] as i32 > p[1] as i32 + 60)
            .count()
    };
    let (r_dec, r_uniform, r_gauss) = (red(1), red(2), red(3));
    assert!(
        r_uniform > 10 * r_dec.max(1) && r_gauss > 10 * r_dec.max(1),
        "red pixels: dec {r_dec}, uniform {r_uniform}, gaussian {r_gauss}"
    );
    assert_eq!(red(0), 0, "the rest row is not coloured by distortion");
    let bytes = std::fs::metadata(out.join("compare-weights.png"))
        .unwrap()
        .len();
    assert!(bytes < 300_000, "{bytes} bytes");
}
