//! Command-line flags override the edit file; `--no-temporal-anchors` lets
//! the edit reach the window ends.

mod common;

use common::{run_edit, small_bar};

#[test]
fn flags_override_the_edit_file() {
    let tmp = tempfile::tempdir().unwrap();
    let seq = small_bar(&tmp.path().join("seq"));
    let v = seq.n_vertices();
    // Bottom ring outside the ROI (held in every frame), top cap moved at frame 2.
    let roi: Vec<usize> = (8..v).filter(|&i| i != v - 2).collect();
    let top = seq.frame(2)[v - 1];
    let edit = serde_json::json!({
        "beta": 2.0, "window": [0, 4], "roi": roi, "time": "free", "temporal_anchors": true,
        "key_frames": [ { "frame": 2, "handles": [ { "vertex": v - 1, "target": [top[0] + 0.3, top[1], top[2]] } ] } ],
    });
    std::fs::write(tmp.path().join("e.json"), edit.to_string()).unwrap();
    let (seq_dir, edit_path) = (tmp.path().join("seq"), tmp.path().join("e.json"));
    let run = |out: &str, extra: &[&str]| -> (serde_json::Value, Vec<[f64; 3]>) {
        let out = tmp.path().join(out);
        let report = run_edit(&seq_dir, &edit_path, &out, extra);
        let frame0 = meshseq::io::read_obj(&out.join("frame-000.obj")).unwrap();
        (report, frame0.positions)
    };
    let (anchored, frame0) = run("a", &[]);
    assert_eq!(anchored["options"]["beta"], 2.0);
    assert_eq!(anchored["options"]["time"], "free");
    assert_eq!(anchored["options"]["temporal_anchors"], true);
    assert_eq!(anchored["roi_vertices"], roi.len());
    let moved = |p: &[[f64; 3]]| {
        p.iter()
            .zip(seq.frame(0))
            .map(|(a, b)| meshseq::geometry::norm(meshseq::geometry::sub(*a, *b)))
            .fold(0.0, f64::max)
    };
    assert!(
        moved(&frame0) < 1e-6,
        "anchored window end moved by {}",
        moved(&frame0)
    );

    let (free, frame0) = run(
        "b",
        &[
            "--beta",
            "0.01",
            "--no-temporal-anchors",
            "--time",
            "fixed",
            "--window",
            "0:3",
            "--max-iterations",
            "7",
        ],
    );
    assert_eq!(free["options"]["beta"], 0.01);
    assert_eq!(free["options"]["time"], "fixed");
    assert_eq!(free["options"]["temporal_anchors"], false);
    assert_eq!(free["options"]["max_iterations"], 7);
    assert_eq!(free["window"], serde_json::json!([0, 3]));
    assert_eq!(free["max_time_drift"], 0.0);
    assert!(free["iterations"].as_u64().unwrap() <= 7);
    assert!(
        moved(&frame0) > 0.01,
        "free window end moved by only {}",
        moved(&frame0)
    );

    // The stopping rules: a tighter coordinate tolerance (relative to the
    // diagonal) and the objective rule off take more iterations.
    let diag = seq.bounding_box_diagonal();
    let close =
        |v: &serde_json::Value, want: f64| (v.as_f64().unwrap() - want).abs() <= 1e-9 * want;
    assert!(close(&anchored["options"]["tolerance"], 1e-3 * diag));
    assert_eq!(anchored["options"]["objective_tolerance"], 1e-5);
    let (tight, _) = run(
        "c",
        &[
            "--tolerance",
            "1e-7",
            "--objective-tolerance",
            "0",
            "--max-iterations",
            "2000",
        ],
    );
    assert!(close(&tight["options"]["tolerance"], 1e-7 * diag));
    assert_eq!(tight["options"]["objective_tolerance"], 0.0);
    assert_eq!(tight["stopped_by"], "converged: coordinate tolerance");
    assert!(
        tight["iterations"].as_u64().unwrap() > anchored["iterations"].as_u64().unwrap(),
        "{} vs {}",
        tight["iterations"],
        anchored["iterations"]
    );
}
