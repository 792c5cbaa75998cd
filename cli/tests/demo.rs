//! `meshseq demo`: outputs, the picture's grid, and the effect of beta in it.

mod common;

use common::{HANDLE, Picture, TILE_BACKGROUND, arg, files_below, meshseq_ok};

#[test]
fn demo_writes_sequences_and_a_picture_showing_beta() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("demo-out");
    let stdout = meshseq_ok(&["demo", "--out", arg(&out)]);
    assert!(stdout.contains("beta-effect.png"), "{stdout}");

    // Every beta has all 7 frames, and they parse back (same V as the rest bar).
    let files = files_below(&out);
    for dir in ["rest", "beta-1000", "beta-10", "beta-0.1"] {
        for k in 0..7 {
            let f = format!("{dir}/frame-{k:03}.obj");
            assert!(files.contains(&f), "{f} missing from {files:?}");
        }
    }
    assert!(files.iter().all(|f| !f.contains("partial")), "{files:?}");
    let rest = meshseq::io::read_obj(&out.join("rest/frame-003.obj")).unwrap();
    let soft = meshseq::io::read_obj(&out.join("beta-0.1/frame-003.obj")).unwrap();
    assert_eq!(rest.positions.len(), soft.positions.len());
    assert_eq!(rest.triangles, soft.triangles);

    // 3 rows (beta) x 7 columns (frames) of equal tiles, each showing the bar.
    let pic = Picture::read(&out.join("beta-effect.png"));
    let (cols, rows) = pic.tile_grid(TILE_BACKGROUND);
    assert_eq!(cols.len(), 7, "{cols:?}");
    assert_eq!(rows.len(), 3, "{rows:?}");
    assert!(cols.iter().all(|c| c.1 == cols[0].1) && rows.iter().all(|r| r.1 == rows[0].1));
    let last = (cols[6].0 + cols[6].1, rows[2].0 + rows[2].1);
    assert!(
        pic.width >= last.0 && pic.width <= last.0 + 8,
        "{} vs {last:?}",
        pic.width
    );
    assert!(
        pic.height >= last.1 && pic.height <= last.1 + 8,
        "{} vs {last:?}",
        pic.height
    );
    let tile = |r: usize, c: usize| pic.tile(cols[c], rows[r]);
    for r in 0..3 {
        for c in 0..7 {
            let t = tile(r, c);
            let drawn = t.iter().filter(|&&p| p != TILE_BACKGROUND).count();
            assert!(
                drawn > t.len() / 20,
                "tile ({r}, {c}) is nearly empty: {drawn}"
            );
            let handles = t.contains(&HANDLE);
            assert_eq!(handles, c == 3, "handle marks in tile ({r}, {c})");
        }
    }
    // beta = 1000 (row 0): frame 1 is still the straight bar of frame 0;
    // beta = 0.1 (row 2): frame 1 follows the key frame, so it differs.
    assert_eq!(tile(0, 1), tile(0, 0));
    assert_ne!(tile(2, 1), tile(2, 0));
    // The window ends are anchored at rest for every beta.
    assert_eq!(tile(2, 6), tile(0, 6));
}

#[test]
fn demo_output_is_deterministic() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    meshseq_ok(&["demo", "--out", arg(&a)]);
    meshseq_ok(&["demo", "--out", arg(&b)]);
    for f in ["beta-effect.png", "beta-10/frame-002.obj", "edit.json"] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
}
