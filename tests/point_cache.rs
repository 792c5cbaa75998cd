//! Point caches (MDD, PC2) on the shared elastic cow: a rest OBJ plus a
//! cache loads as the same sequence (to f32 rounding), files round-trip bit
//! for bit, and a cache that does not fit its rest mesh is refused by name.

mod common;

use std::fs;
use std::path::PathBuf;

use meshseq::io::{CacheFormat, CacheTiming, PointCache, read_cache_sequence, read_point_cache};
use meshseq::{ErrorKind, SequenceOptions};

/// A fresh folder under the system temp dir for test `name`.
fn scratch(name: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("meshseq-point-cache-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn the_cow_round_trips_through_mdd_and_pc2() {
    let Some(seq) = common::load("elastic-cow") else {
        return;
    };
    let dir = scratch("cow");
    let v = seq.n_vertices();
    let rest = dir.join("rest.obj");
    fs::write(
        &rest,
        meshseq::io::obj_text(seq.frame(0), seq.connectivity().triangles()),
    )
    .unwrap();
    let rounded: Vec<[f64; 3]> = seq
        .positions()
        .iter()
        .map(|p| p.map(|x| f64::from(x as f32)))
        .collect();
    let timings = [
        (
            CacheFormat::Mdd,
            CacheTiming::Times((0..seq.n_frames()).map(|k| k as f32 / 24.0).collect()),
        ),
        (
            CacheFormat::Pc2,
            CacheTiming::Samples {
                start: 1.0,
                rate: 1.0,
            },
        ),
    ];
    for (format, timing) in timings {
        let cache = PointCache::from_positions(v, seq.positions(), timing.clone()).unwrap();
        let path = dir.join(format!("cow.{}", format.extension()));
        let bytes = cache.to_bytes(format).unwrap();
        fs::write(&path, &bytes).unwrap();

        let (read_format, read) = read_point_cache(&path).unwrap();
        assert_eq!(read_format, format);
        assert_eq!(read, cache);
        assert_eq!(read.to_bytes(format).unwrap(), bytes, "{format:?} bytes");

        let (loaded, loaded_format, loaded_timing) =
            read_cache_sequence(&rest, &path, SequenceOptions::default()).unwrap();
        assert_eq!(loaded_format, format);
        assert_eq!(loaded_timing, timing);
        assert_eq!(loaded.n_frames(), seq.n_frames());
        assert_eq!(
            loaded.connectivity().triangles(),
            seq.connectivity().triangles()
        );
        assert_eq!(loaded.positions(), rounded.as_slice());
        assert_eq!(loaded.times(), cache.times().as_slice());
        // Writing the loaded sequence again gives the same file.
        let again = PointCache::from_positions(v, loaded.positions(), loaded_timing).unwrap();
        assert_eq!(again.to_bytes(format).unwrap(), bytes);
    }
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_cache_that_does_not_fit_its_rest_mesh_is_refused() {
    let dir = scratch("mismatch");
    let rest = dir.join("rest.obj");
    fs::write(
        &rest,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 1 4 2\nf 2 4 3\n",
    )
    .unwrap();
    let points = vec![[0.0, 0.0, 0.0]; 2 * 5];
    let cache = PointCache::new(5, points, CacheTiming::Times(vec![0.0, 1.0])).unwrap();
    let path = dir.join("five.mdd");
    fs::write(&path, cache.to_bytes(CacheFormat::Mdd).unwrap()).unwrap();
    let e = read_cache_sequence(&rest, &path, SequenceOptions::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::DimensionMismatch);
    assert!(
        e.message().contains("5 points per frame") && e.message().contains("has 4 vertices"),
        "{e}"
    );

    // Times that do not increase are named with the file.
    let tet: Vec<[f32; 3]> = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ]
    .repeat(2);
    let cache = PointCache::new(4, tet, CacheTiming::Times(vec![1.0, 1.0])).unwrap();
    let path = dir.join("still.mdd");
    fs::write(&path, cache.to_bytes(CacheFormat::Mdd).unwrap()).unwrap();
    let e = read_cache_sequence(&rest, &path, SequenceOptions::default()).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::TimesNotIncreasing);
    assert!(e.message().starts_with(&path.display().to_string()), "{e}");

    let e = read_point_cache(&dir.join("rest.abc")).unwrap_err();
    assert_eq!(e.kind(), ErrorKind::InvalidArgument);
    assert!(e.message().contains(".mdd or .pc2"), "{e}");
    fs::remove_dir_all(&dir).unwrap();
}
