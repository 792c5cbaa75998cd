//! `meshseq edit` end to end on the shared elastic cow (a 6-frame window):
//! OBJ frames parse back to exactly the library's result, the glTF file has
//! one morph target per frame, the report and the contact sheet are complete.

mod common;

use std::sync::Arc;

use common::{HANDLE, Picture, TILE_BACKGROUND, arg, data_dir, files_below, meshseq_ok};
use meshseq::geometry::{Vec3, norm, sub};
use meshseq::{ArapOptions, ArapSession, KeyFrame};
use meshseq::{MeshSequence, SequenceOptions};

const KEY: usize = 10;
const WINDOW: (usize, usize) = (8, 13);

/// Vertices of frame `KEY` whose height satisfies `keep`.
fn by_height(seq: &MeshSequence, keep: impl Fn(f64) -> bool) -> Vec<u32> {
    let f = seq.frame(KEY);
    (0..f.len() as u32)
        .filter(|&i| keep(f[i as usize][1]))
        .collect()
}

#[test]
fn edit_elastic_cow_end_to_end() {
    let Some(data) = data_dir() else { return };
    let cow_dir = data.join("elastic-cow");
    let seq = Arc::new(
        meshseq::io::read_obj_sequence(&cow_dir, None, SequenceOptions::default()).unwrap(),
    );
    let (lo, hi) = seq.bounding_box();
    let (v, k) = (seq.n_vertices(), seq.n_frames());
    // Top 10% of the key frame pushed sideways, bottom 15% held, and one
    // explicit handle in between.
    let ys: Vec<f64> = seq.frame(KEY).iter().map(|p| p[1]).collect();
    let (ymin, ymax) = ys
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &y| (a.min(y), b.max(y)));
    let top = by_height(&seq, |y| y > ymax - 0.1 * (ymax - ymin));
    let bottom = by_height(&seq, |y| y < ymin + 0.15 * (ymax - ymin));
    let middle = by_height(&seq, |y| (y - 0.5 * (ymin + ymax)).abs() < 0.01)[0];
    let mp = seq.frame(KEY)[middle as usize];
    let shift = 0.05 * norm(sub(hi, lo));
    let edit = serde_json::json!({
        "beta": 1.0,
        "window": [0, k - 1],
        "key_frames": [ {
            "frame": KEY,
            "handles": [ { "vertex": middle, "target": [mp[0], mp[1], mp[2] + 0.5 * shift] } ],
            "moves": [ { "vertices": top, "translate": [shift, 0.0, 0.0] } ],
            "fixed": bottom,
        } ],
    });
    let tmp = tempfile::tempdir().unwrap();
    let edit_path = tmp.path().join("cow-edit.json");
    std::fs::write(&edit_path, serde_json::to_string_pretty(&edit).unwrap()).unwrap();
    let out = tmp.path().join("out");
    // The window on the command line overrides the file's.
    let window = format!("{}:{}", WINDOW.0, WINDOW.1);
    let stdout = meshseq_ok(&[
        "edit",
        arg(&cow_dir),
        "--edit",
        arg(&edit_path),
        "--out",
        arg(&out),
        "--window",
        &window,
        "--view",
        "x",
    ]);
    assert!(stdout.contains("ARAP:"), "{stdout}");

    let mut expected: Vec<String> = (0..k).map(|f| format!("frame-{f:03}.obj")).collect();
    expected.extend(["contact-sheet.png", "edited.glb", "report.json"].map(String::from));
    expected.sort();
    assert_eq!(files_below(&out), expected);

    // The same edit through the library: the files hold exactly its result.
    let mut handles: Vec<(u32, Vec3)> = vec![(middle, [mp[0], mp[1], mp[2] + 0.5 * shift])];
    handles.extend(top.iter().map(|&i| {
        let p = seq.frame(KEY)[i as usize];
        (i, [p[0] + shift, p[1], p[2]])
    }));
    handles.extend(bottom.iter().map(|&i| (i, seq.frame(KEY)[i as usize])));
    handles.sort_by_key(|h| h.0);
    let mut session = ArapSession::new(seq.clone(), ArapOptions::default()).unwrap();
    session.set_window(WINDOW.0, WINDOW.1).unwrap();
    session
        .set_key_frames(vec![KeyFrame::Handles {
            frame: KEY,
            handles: handles.clone(),
            method: Default::default(),
        }])
        .unwrap();
    let stats = session.deform(None).unwrap();

    let mut written = Vec::with_capacity(k * v);
    for f in 0..k {
        let mesh = meshseq::io::read_obj(&out.join(format!("frame-{f:03}.obj"))).unwrap();
        assert_eq!(
            &mesh.triangles,
            seq.connectivity().triangles(),
            "faces of frame {f}"
        );
        assert_eq!(mesh.positions.len(), v);
        let same_bits = mesh
            .positions
            .iter()
            .zip(session.frame(f))
            .all(|(a, b)| a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits()));
        assert!(same_bits, "frame {f} differs from the library's result");
        if f < WINDOW.0 || f > WINDOW.1 {
            assert_eq!(
                mesh.positions,
                seq.frame(f),
                "frame {f} outside the window changed"
            );
        }
        written.extend(mesh.positions);
    }
    // The edit did something, and met its handles.
    let key_move = |f: usize| {
        (0..v)
            .map(|i| norm(sub(written[f * v + i], seq.frame(f)[i])))
            .fold(0.0, f64::max)
    };
    assert!(key_move(KEY) > 0.5 * shift, "{}", key_move(KEY));
    for &(i, target) in &handles {
        let d = norm(sub(written[KEY * v + i as usize], target));
        assert!(d < 1e-3 * shift, "handle {i} is {d} from its target");
    }

    // report.json
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["iterations"], stats.iterations);
    assert_eq!(
        report["energy"].as_array().unwrap().len(),
        stats.iterations + 1
    );
    assert_eq!(
        report["energy"][0].as_f64().unwrap().to_bits(),
        stats.energy[0].to_bits()
    );
    assert_eq!(report["window"], serde_json::json!([WINDOW.0, WINDOW.1]));
    assert_eq!(report["key_frames"], serde_json::json!([KEY]));
    assert_eq!(
        report["constraint_residual"].as_f64().unwrap(),
        stats.constraint_residual
    );
    assert!(report["max_time_drift"].as_f64().unwrap() >= 0.0);
    for t in [
        "setup",
        "factorisation",
        "local_steps",
        "global_steps",
        "total",
    ] {
        assert!(
            report["timings_seconds"][t].as_f64().is_some(),
            "timing {t}"
        );
    }

    // edited.glb: one mesh, V vertices, K morph targets, an animation over K keys.
    let glb = gltf::Gltf::open(out.join("edited.glb")).unwrap();
    let blob = glb.blob.clone().unwrap();
    assert_eq!(glb.meshes().count(), 1);
    let prim = glb.meshes().next().unwrap().primitives().next().unwrap();
    let reader = prim.reader(|_| Some(&blob));
    let base: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
    assert_eq!(base.len(), v);
    assert_eq!(
        reader.read_indices().unwrap().into_u32().count(),
        3 * seq.n_triangles()
    );
    let targets: Vec<Vec<[f32; 3]>> = reader
        .read_morph_targets()
        .map(|(p, _, _)| p.unwrap().collect())
        .collect();
    assert_eq!(targets.len(), k);
    for (f, t) in targets.iter().enumerate() {
        assert_eq!(t.len(), v);
        for i in [0, v / 2, v - 1] {
            let expected = [0, 1, 2].map(|d| (written[f * v + i][d] - written[i][d]) as f32);
            assert_eq!(t[i], expected, "target {f} vertex {i}");
        }
    }
    let animation = glb.animations().next().unwrap();
    let sampler = animation.samplers().next().unwrap();
    assert_eq!(sampler.input().count(), k);
    assert_eq!(sampler.output().count(), k * k);

    // contact-sheet.png: rows original / edited, one column per window frame,
    // handles marked in the key frame's column only.
    let pic = Picture::read(&out.join("contact-sheet.png"));
    let (cols, rows) = pic.tile_grid(TILE_BACKGROUND);
    assert_eq!(
        (cols.len(), rows.len()),
        (WINDOW.1 - WINDOW.0 + 1, 2),
        "{cols:?} {rows:?}"
    );
    for (c, &col) in cols.iter().enumerate() {
        let marked = pic.tile(col, rows[1]).contains(&HANDLE);
        assert_eq!(marked, WINDOW.0 + c == KEY, "handles in column {c}");
    }
    // The window ends are anchored: original and edited tiles agree there up
    // to colour; the key frame's do not.
    let silhouette = |c: usize, r: usize| -> Vec<bool> {
        pic.tile(cols[c], rows[r])
            .iter()
            .map(|&p| p != TILE_BACKGROUND)
            .collect()
    };
    assert_eq!(silhouette(0, 0), silhouette(0, 1));
    assert_ne!(silhouette(KEY - WINDOW.0, 0), silhouette(KEY - WINDOW.0, 1));
}
