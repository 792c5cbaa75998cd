//! `--rest REST.obj --cache FILE.mdd|FILE.pc2` instead of a folder: the same
//! sequence gives the same results, `edit` writes the cache format it read,
//! and a malformed cache is refused by name with nothing written.

mod common;

use std::fs;
use std::path::Path;

use common::{arg, files_below, meshseq, meshseq_ok, write_sequence};
use meshseq::io::{CacheFormat, CacheTiming, PointCache, read_point_cache};
use meshseq::{MeshSequence, SequenceOptions};

const BAR_EDIT: &str = r#"{ "key_frames": [ { "frame": 2,
    "handles": [ { "vertex": 49, "target": [0.3, 0.9, 0.0] } ],
    "fixed": [48] } ] }"#;

/// The small bending bar with positions rounded to f32 (so that a cache
/// holds it exactly), written as `seq/` frames, `rest.obj`, `bar.mdd` and
/// `bar.pc2` (times 0, 1, ..., K-1 in both).
fn setup(tmp: &Path) -> MeshSequence {
    let shape = meshseq::BarShape {
        n_around: 8,
        n_along: 6,
        ..Default::default()
    };
    let bar = shape.bending_sequence(5, 1.0).unwrap();
    let rounded: Vec<[f64; 3]> = bar
        .positions()
        .iter()
        .map(|p| p.map(|x| f64::from(x as f32)))
        .collect();
    let seq = bar
        .with_positions(rounded, SequenceOptions::default())
        .unwrap();
    write_sequence(&seq, &tmp.join("seq"));
    let triangles = seq.connectivity().triangles();
    fs::write(
        tmp.join("rest.obj"),
        meshseq::io::obj_text(seq.frame(0), triangles),
    )
    .unwrap();
    let v = seq.n_vertices();
    let times = (0..seq.n_frames()).map(|k| k as f32).collect();
    let mdd = PointCache::from_positions(v, seq.positions(), CacheTiming::Times(times)).unwrap();
    fs::write(tmp.join("bar.mdd"), mdd.to_bytes(CacheFormat::Mdd).unwrap()).unwrap();
    let samples = CacheTiming::Samples {
        start: 0.0,
        rate: 1.0,
    };
    let pc2 = PointCache::from_positions(v, seq.positions(), samples).unwrap();
    fs::write(tmp.join("bar.pc2"), pc2.to_bytes(CacheFormat::Pc2).unwrap()).unwrap();
    fs::write(tmp.join("edit.json"), BAR_EDIT).unwrap();
    seq
}

/// A Matrix Market file without its comment lines (which name the input).
fn entries(path: &Path) -> String {
    fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('%'))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn a_cache_gives_the_folders_laplacian_and_edit() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let seq = setup(t);
    let (rest, edit_json) = (t.join("rest.obj"), t.join("edit.json"));
    meshseq_ok(&[
        "laplacian",
        arg(&t.join("seq")),
        "--beta",
        "0.5",
        "--out",
        arg(&t.join("dir.mtx")),
    ]);
    for ext in ["mdd", "pc2"] {
        let cache = t.join(format!("bar.{ext}"));
        let info = meshseq_ok(&[
            "info",
            "--rest",
            arg(&t.join("rest.obj")),
            "--cache",
            arg(&cache),
        ]);
        assert!(info.contains("V = 50") && info.contains("K = 5"), "{info}");
        let mtx = t.join(format!("{ext}.mtx"));
        meshseq_ok(&[
            "laplacian",
            "--rest",
            arg(&t.join("rest.obj")),
            "--cache",
            arg(&cache),
            "--beta",
            "0.5",
            "--out",
            arg(&mtx),
        ]);
        assert_eq!(entries(&mtx), entries(&t.join("dir.mtx")), "{ext}");
    }

    // The folder's edit, as OBJ frames.
    let edit = |input: &[&str], out: &Path, extra: &[&str]| {
        let mut args = vec!["edit"];
        args.extend(input);
        args.extend(["--edit", arg(&edit_json), "--out", arg(out)]);
        args.extend(extra);
        meshseq_ok(&args);
    };
    edit(&[arg(&t.join("seq"))], &t.join("out-dir"), &[]);
    let expected =
        meshseq::io::read_obj_sequence(&t.join("out-dir"), None, SequenceOptions::default())
            .unwrap();
    let expected: Vec<[f32; 3]> = expected
        .positions()
        .iter()
        .map(|p| p.map(|x| x as f32))
        .collect();

    for (ext, format) in [("mdd", CacheFormat::Mdd), ("pc2", CacheFormat::Pc2)] {
        let cache = t.join(format!("bar.{ext}"));
        let input = ["--rest", arg(&rest), "--cache", arg(&cache)];
        let out = t.join(format!("out-{ext}"));
        edit(&input, &out, &[]);
        let files = files_below(&out);
        assert!(files.contains(&format!("edited.{ext}")), "{files:?}");
        assert!(!files.iter().any(|f| f.ends_with(".obj")), "{files:?}");
        let (read_format, edited) = read_point_cache(&out.join(format!("edited.{ext}"))).unwrap();
        assert_eq!(read_format, format);
        assert_eq!(
            edited.points(),
            expected.as_slice(),
            "{ext}: the folder's edit"
        );
        let (_, original) = read_point_cache(&cache).unwrap();
        assert_eq!(edited.timing(), original.timing(), "{ext}: timing kept");
        assert_ne!(edited.points(), original.points());

        let out = t.join(format!("out-{ext}-obj"));
        edit(&input, &out, &["--obj-frames"]);
        let files = files_below(&out);
        assert_eq!(
            files.iter().filter(|f| f.ends_with(".obj")).count(),
            seq.n_frames()
        );
        assert!(files.contains(&format!("edited.{ext}")), "{files:?}");
    }
}

#[test]
fn malformed_caches_are_refused_with_nothing_written() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    setup(t);
    let bytes = fs::read(t.join("bar.pc2")).unwrap();
    let cases: [(&str, Vec<u8>, &[&str]); 3] = [
        (
            "truncated.pc2",
            bytes[..bytes.len() - 6].to_vec(),
            &["truncated.pc2", "truncated"],
        ),
        (
            "nan.pc2",
            {
                let mut b = bytes.clone();
                b[32..36].copy_from_slice(&f32::NAN.to_le_bytes());
                b
            },
            &["nan.pc2", "frame 0, point 0", "not finite"],
        ),
        (
            "short.mdd",
            fs::read(t.join("bar.mdd")).unwrap()[..7].to_vec(),
            &["short.mdd", "header"],
        ),
    ];
    for (name, data, needles) in cases {
        let path = t.join(name);
        fs::write(&path, data).unwrap();
        let out = t.join("out");
        let o = meshseq(&[
            "edit",
            "--rest",
            arg(&t.join("rest.obj")),
            "--cache",
            arg(&path),
            "--edit",
            arg(&t.join("edit.json")),
            "--out",
            arg(&out),
        ]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{name}: {stderr}");
        for n in needles {
            assert!(stderr.contains(n), "{name}: {n:?} not in {stderr}");
        }
        assert!(!out.exists(), "{name}: output written");
    }

    // A cache of another mesh: the counts are named.
    let other = t.join("other.obj");
    fs::write(
        &other,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n",
    )
    .unwrap();
    let o = meshseq(&[
        "info",
        "--rest",
        arg(&other),
        "--cache",
        arg(&t.join("bar.mdd")),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("50 points per frame") && stderr.contains("has 4 vertices"),
        "{stderr}"
    );

    // A folder and a cache at once, or a cache without its rest mesh: usage errors.
    let o = meshseq(&[
        "info",
        arg(&t.join("seq")),
        "--rest",
        arg(&other),
        "--cache",
        arg(&t.join("bar.mdd")),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = meshseq(&["info", "--cache", arg(&t.join("bar.mdd"))]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn smooth_and_filter_on_a_cache_write_the_cache_format_they_read() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    let seq = setup(t);
    let (rest, folder) = (t.join("rest.obj"), t.join("seq"));
    // (command, its options, the cache's stem)
    let runs: [(&str, &[&str], &str); 2] = [
        (
            "smooth",
            &["--strength", "0.2", "--iterations", "2"],
            "edited",
        ),
        ("filter", &["--k", "6"], "filtered"),
    ];
    for (command, options, stem) in runs {
        let folder_out = t.join(format!("{command}-dir"));
        let mut args = vec![command, arg(&folder)];
        args.extend(options);
        args.extend(["--out", arg(&folder_out)]);
        meshseq_ok(&args);
        let expected =
            meshseq::io::read_obj_sequence(&folder_out, None, SequenceOptions::default()).unwrap();
        let expected: Vec<[f32; 3]> = expected
            .positions()
            .iter()
            .map(|p| p.map(|x| x as f32))
            .collect();
        for (ext, format) in [("mdd", CacheFormat::Mdd), ("pc2", CacheFormat::Pc2)] {
            let cache = t.join(format!("bar.{ext}"));
            let out = t.join(format!("{command}-{ext}"));
            let mut args = vec![command, "--rest", arg(&rest), "--cache", arg(&cache)];
            args.extend(options);
            args.extend(["--out", arg(&out)]);
            meshseq_ok(&args);
            let files = files_below(&out);
            let name = format!("{stem}.{ext}");
            assert!(files.contains(&name), "{command}: {files:?}");
            assert!(!files.iter().any(|f| f.ends_with(".obj")), "{files:?}");
            let (read_format, result) = read_point_cache(&out.join(&name)).unwrap();
            assert_eq!(read_format, format);
            assert_eq!(result.points(), expected.as_slice(), "{command} {ext}");
            let (_, original) = read_point_cache(&cache).unwrap();
            assert_eq!(result.timing(), original.timing());
            assert_eq!(result.points().len(), seq.n_vertices() * seq.n_frames());
        }
    }
}
