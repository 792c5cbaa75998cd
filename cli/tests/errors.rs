//! Errors a user can act on: one line on stderr, the documented exit code,
//! and no output files left behind.

mod common;

use std::fs;
use std::path::Path;

use common::{arg, files_below, meshseq, small_bar};

/// A valid edit of the small bar (V = 50, 5 frames): top cap centre moved,
/// bottom cap centre fixed, at frame 2.
const BAR_EDIT: &str = r#"{ "key_frames": [ { "frame": 2,
    "handles": [ { "vertex": 49, "target": [0.3, 0.9, 0.0] } ],
    "fixed": [48] } ] }"#;

/// Runs `meshseq args`, expects exit `code` and one stderr line
/// `meshseq: error: ...` containing every `needle`; returns that line.
fn fails(args: &[&str], code: i32, needles: &[&str]) -> String {
    let out = meshseq(args);
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(code), "meshseq {args:?}: {stderr}");
    assert!(
        out.stdout.is_empty(),
        "stdout on failure: {:?}",
        String::from_utf8_lossy(&out.stdout)
    );
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "not one line: {stderr:?}");
    assert!(lines[0].starts_with("meshseq: error: "), "{stderr}");
    for n in needles {
        assert!(lines[0].contains(n), "{n:?} not in {stderr:?}");
    }
    lines[0].to_string()
}

/// A temp folder with the bar in `seq/` and its edit in `edit.json`.
fn bar_setup() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    small_bar(&tmp.path().join("seq"));
    fs::write(tmp.path().join("edit.json"), BAR_EDIT).unwrap();
    tmp
}

fn edit_args(tmp: &Path) -> Vec<String> {
    [
        "edit",
        arg(&tmp.join("seq")),
        "--edit",
        arg(&tmp.join("edit.json")),
        "--out",
        arg(&tmp.join("out")),
    ]
    .map(String::from)
    .to_vec()
}

fn run_edit(tmp: &Path, extra: &[&str], code: i32, needles: &[&str]) -> String {
    let mut args = edit_args(tmp);
    args.extend(extra.iter().map(|s| s.to_string()));
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    fails(&args, code, needles)
}

#[test]
fn the_valid_bar_edit_succeeds() {
    // The fixture itself is fine, so the failures below are the tested cause.
    let tmp = bar_setup();
    let args = edit_args(tmp.path());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let out = meshseq(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(tmp.path().join("out/report.json").is_file());
}

#[test]
fn missing_folder() {
    fails(
        &["info", "/nonexistent/meshseq-seq"],
        1,
        &["/nonexistent/meshseq-seq: no such folder"],
    );
    let tmp = bar_setup();
    let missing = tmp.path().join("nope.json");
    let mut args = edit_args(tmp.path());
    args[3] = arg(&missing).to_string();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    fails(&args, 1, &["nope.json: no such edit file"]);
    assert!(!tmp.path().join("out").exists());
}

#[test]
fn corrupted_obj_names_file_and_line_and_writes_nothing() {
    let tmp = bar_setup();
    let frame = tmp.path().join("seq/frame-002.obj");
    let text = fs::read_to_string(&frame).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    lines[2] = "v 0.1 zz 0.3";
    fs::write(&frame, lines.join("\n")).unwrap();
    run_edit(tmp.path(), &[], 1, &["frame-002.obj:3"]);
    assert!(!tmp.path().join("out").exists());
    fails(
        &["info", arg(&tmp.path().join("seq"))],
        1,
        &["frame-002.obj:3"],
    );
}

#[test]
fn frames_that_disagree() {
    let tmp = bar_setup();
    let frame = tmp.path().join("seq/frame-003.obj");
    let text = fs::read_to_string(&frame).unwrap();
    // Drop the last face.
    let kept: Vec<&str> = text.lines().collect();
    fs::write(&frame, kept[..kept.len() - 1].join("\n")).unwrap();
    run_edit(tmp.path(), &[], 1, &["frame-003.obj", "face list differs"]);
    assert!(!tmp.path().join("out").exists());
}

#[test]
fn bad_json_names_the_field_and_line() {
    let tmp = bar_setup();
    let bad = BAR_EDIT.replace("[0.3, 0.9, 0.0]", "[0.3, 0.9]");
    fs::write(tmp.path().join("edit.json"), bad).unwrap();
    run_edit(
        tmp.path(),
        &[],
        1,
        &["edit.json: key_frames[0].handles[0].target", "line 2"],
    );
    let typo = BAR_EDIT.replace("\"fixed\"", "\"fix\"");
    fs::write(tmp.path().join("edit.json"), typo).unwrap();
    run_edit(
        tmp.path(),
        &[],
        1,
        &["key_frames[0]", "unknown field `fix`", "line 3"],
    );
    fs::write(tmp.path().join("edit.json"), "{ \"key_frames\": [ ").unwrap();
    run_edit(tmp.path(), &[], 1, &["edit.json", "EOF"]);
    assert!(!tmp.path().join("out").exists());
}

#[test]
fn vertices_and_frames_out_of_range() {
    let tmp = bar_setup();
    fs::write(
        tmp.path().join("edit.json"),
        BAR_EDIT.replace("[48]", "[48, 50]"),
    )
    .unwrap();
    run_edit(
        tmp.path(),
        &[],
        1,
        &["key_frames[0].fixed[1]: vertex 50 is out of range (V = 50)"],
    );
    fs::write(
        tmp.path().join("edit.json"),
        BAR_EDIT.replace("\"frame\": 2", "\"frame\": 5"),
    )
    .unwrap();
    run_edit(
        tmp.path(),
        &[],
        1,
        &["key_frames[0].frame: frame 5 is out of range"],
    );
    assert!(!tmp.path().join("out").exists());
}

#[test]
fn impossible_windows() {
    let tmp = bar_setup();
    run_edit(
        tmp.path(),
        &["--window", "2:9"],
        1,
        &["window [2, 9] is impossible", "frames 0..=4"],
    );
    run_edit(
        tmp.path(),
        &["--window", "3:4"],
        1,
        &["key frame 2 is outside the window [3, 4]"],
    );
    assert!(!tmp.path().join("out").exists());
}

#[test]
fn usage_errors_exit_with_2() {
    let tmp = bar_setup();
    for (extra, needle) in [
        (&["--window", "3"][..], "--window"),
        (&["--window", "4:1"][..], "ends before it starts"),
        (&["--beta", "-1"][..], "beta must be finite and > 0"),
        (
            &["--tolerance", "-0.001"][..],
            "the tolerance must be finite and >= 0",
        ),
        (
            &["--objective-tolerance", "nan"][..],
            "the tolerance must be finite",
        ),
        (&["--time", "sideways"][..], "--time"),
        (&["--bogus"][..], "--bogus"),
    ] {
        let mut args = edit_args(tmp.path());
        args.extend(extra.iter().map(|s| s.to_string()));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let out = meshseq(&args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{extra:?}: {stderr}");
        assert!(stderr.contains(needle), "{needle:?} not in {stderr}");
    }
    let out = meshseq(&["laplacian", arg(&tmp.path().join("seq")), "--out", "x.mtx"]);
    assert_eq!(out.status.code(), Some(2), "--beta is required");
    assert!(!tmp.path().join("out").exists());
}

#[test]
fn a_failure_while_writing_leaves_no_output_files() {
    let tmp = bar_setup();
    let out = tmp.path().join("out");
    // A folder where report.json should go: writing succeeds under the
    // temporary names, the final rename fails.
    fs::create_dir_all(out.join("report.json/keep")).unwrap();
    run_edit(tmp.path(), &[], 1, &["report.json"]);
    assert_eq!(files_below(&out), Vec::<String>::new(), "no file at all");
    assert!(
        out.join("report.json/keep").is_dir(),
        "what was there stays"
    );
    // The Laplacian and its mass file are all-or-nothing too.
    let mtx = tmp.path().join("l.mtx");
    fs::create_dir_all(tmp.path().join("l.mass.mtx/keep")).unwrap();
    fails(
        &[
            "laplacian",
            arg(&tmp.path().join("seq")),
            "--beta",
            "1",
            "--out",
            arg(&mtx),
        ],
        1,
        &["l.mass.mtx"],
    );
    assert!(!mtx.exists());
    let leftovers: Vec<String> = files_below(tmp.path())
        .into_iter()
        .filter(|f| f.contains("partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}
