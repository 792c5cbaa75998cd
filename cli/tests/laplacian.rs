//! `meshseq laplacian` and `meshseq info` on a small procedural sequence:
//! the Matrix Market files parse back to the library's matrices exactly.

mod common;

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use common::{arg, meshseq_ok, small_bar};
use meshseq::{Laplacian, LaplacianOptions, SpatialDual};

/// A parsed coordinate file: header line, size, entries by (row, col), 0-based.
struct Coordinate {
    header: String,
    n: usize,
    declared_nnz: usize,
    entries: HashMap<(usize, usize), f64>,
}

fn read_coordinate(path: &Path) -> Coordinate {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_string();
    let mut lines = lines.skip_while(|l| l.starts_with('%'));
    let size: Vec<usize> = lines
        .next()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    assert_eq!(size[0], size[1]);
    let mut entries = HashMap::new();
    for l in lines {
        let f: Vec<&str> = l.split_whitespace().collect();
        let (r, c): (usize, usize) = (f[0].parse().unwrap(), f[1].parse().unwrap());
        assert!(r >= 1 && c >= 1, "indices are 1-based");
        let old = entries.insert((r - 1, c - 1), f[2].parse::<f64>().unwrap());
        assert!(old.is_none(), "entry ({r}, {c}) twice");
    }
    Coordinate {
        header,
        n: size[0],
        declared_nnz: size[2],
        entries,
    }
}

fn read_array(path: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "%%MatrixMarket matrix array real general"
    );
    let mut lines = lines.skip_while(|l| l.starts_with('%'));
    let size: Vec<usize> = lines
        .next()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    let values: Vec<f64> = lines.map(|l| l.trim().parse().unwrap()).collect();
    assert_eq!((size[0], size[1]), (values.len(), 1));
    values
}

#[test]
fn stiffness_and_mass_round_trip_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let seq_dir = tmp.path().join("bar");
    let seq = Arc::new(small_bar(&seq_dir));
    let out = tmp.path().join("w.mtx");
    let stdout = meshseq_ok(&[
        "laplacian",
        arg(&seq_dir),
        "--beta",
        "2.5",
        "--out",
        arg(&out),
    ]);
    assert!(stdout.contains("w.mass.mtx"), "{stdout}");

    let lap = Laplacian::new(
        seq.clone(),
        &LaplacianOptions {
            beta: 2.5,
            ..Default::default()
        },
    )
    .unwrap();
    let w = lap.stiffness();
    let file = read_coordinate(&out);
    assert_eq!(
        file.header,
        "%%MatrixMarket matrix coordinate real symmetric"
    );
    assert_eq!(file.n, seq.n_vertices() * seq.n_frames());
    // Lower triangle of the full pattern: (nnz + n) / 2 entries.
    assert_eq!(file.declared_nnz, (w.nnz() + w.n()) / 2);
    assert_eq!(file.entries.len(), file.declared_nnz);
    let (p, values) = (w.pattern(), w.values());
    for r in 0..w.n() {
        let row = p.indptr()[r]..p.indptr()[r + 1];
        for (&c, value) in p.indices()[row.clone()].iter().zip(&values[row]) {
            let c = c as usize;
            if c <= r {
                assert_eq!(
                    file.entries[&(r, c)].to_bits(),
                    value.to_bits(),
                    "W[{r}][{c}]"
                );
            } else {
                assert!(
                    !file.entries.contains_key(&(r, c)),
                    "upper entry ({r}, {c}) written"
                );
            }
        }
    }
    // A spatial and a temporal weight sit at global indices k*V + i.
    let v = seq.n_vertices();
    let [i, j] = seq.connectivity().edges()[0].map(|x| x as usize);
    let (hi, lo) = (i.max(j), i.min(j));
    assert_eq!(
        file.entries[&(2 * v + hi, 2 * v + lo)],
        w.get(2 * v + hi, 2 * v + lo)
    );
    assert_eq!(
        file.entries[&(3 * v + 7, 2 * v + 7)],
        w.get(3 * v + 7, 2 * v + 7)
    );
    assert!(w.get(3 * v + 7, 2 * v + 7) > 0.0);

    let mass = read_array(&tmp.path().join("w.mass.mtx"));
    assert_eq!(mass.len(), lap.mass().len());
    assert!(
        mass.iter()
            .zip(lap.mass())
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
}

#[test]
fn unsymmetric_laplacian_is_written_in_full_with_the_barycentric_dual() {
    let tmp = tempfile::tempdir().unwrap();
    let seq_dir = tmp.path().join("bar");
    let seq = Arc::new(small_bar(&seq_dir));
    let out = tmp.path().join("lu.mtx");
    meshseq_ok(&[
        "laplacian",
        arg(&seq_dir),
        "--beta",
        "0.5",
        "--matrix",
        "Lu",
        "--dual",
        "barycentric",
        "--out",
        arg(&out),
    ]);
    let opts = LaplacianOptions {
        beta: 0.5,
        spatial_dual: SpatialDual::Barycentric,
        ..Default::default()
    };
    let lu = Laplacian::new(seq, &opts).unwrap();
    let lu = lu.unsymmetric();
    let file = read_coordinate(&out);
    assert_eq!(file.header, "%%MatrixMarket matrix coordinate real general");
    assert_eq!(file.declared_nnz, lu.nnz());
    let (p, values) = (lu.pattern(), lu.values());
    for r in [0, 5, lu.n() - 1] {
        let row = p.indptr()[r]..p.indptr()[r + 1];
        for (&c, value) in p.indices()[row.clone()].iter().zip(&values[row]) {
            let c = c as usize;
            assert_eq!(
                file.entries[&(r, c)].to_bits(),
                value.to_bits(),
                "Lu[{r}][{c}]"
            );
        }
    }
}

#[test]
fn info_reports_counts_validation_and_motion() {
    let tmp = tempfile::tempdir().unwrap();
    let seq = small_bar(tmp.path());
    let stdout = meshseq_ok(&["info", arg(tmp.path())]);
    let conn = seq.connectivity();
    for expected in [
        format!("V = {}", seq.n_vertices()),
        format!("F = {}", conn.n_triangles()),
        format!("E = {}", conn.n_edges()),
        "K = 5".to_string(),
        "0 edges".to_string(),
        "validation    OK".to_string(),
        "3 -> 4".to_string(),
    ] {
        assert!(
            stdout.contains(&expected),
            "missing {expected:?} in\n{stdout}"
        );
    }
    // The vertex that moves most from frame 0 to 1 (on the top ring, outside the bend).
    let moved = |i: usize| {
        meshseq::geometry::norm(meshseq::geometry::sub(seq.frame(1)[i], seq.frame(0)[i]))
    };
    let most =
        (0..seq.n_vertices()).fold(0, |best, i| if moved(i) > moved(best) { i } else { best });
    assert!(most >= seq.n_vertices() - 10, "{most}");
    let line = stdout.lines().find(|l| l.contains("0 -> 1")).unwrap();
    assert!(line.trim_end().ends_with(&format!(" {most}")), "{line}");
    assert!(line.contains(&format!("{:.6e}", moved(most))), "{line}");
}
