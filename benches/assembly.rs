//! Operator assembly benchmark (`cargo bench --bench assembly`).
//!
//! For each shared sequence: the 3D+t Laplacian (default options) on 1 and 2
//! threads, against a baseline measured in the same run — the per-frame
//! cotangent stiffness and barycentric mass of the same K frames, written as
//! a libigl user would (single-threaded, triplets, then sort and compress per
//! row like Eigen's `setFromTriplets`). Times are medians of `RUNS` runs.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use meshseq::geometry::{Vec3, cross, dot, sub};
use meshseq::{Laplacian, LaplacianOptions, MeshSequence, SequenceOptions};

const RUNS: usize = 9;

/// CPU time of the whole process (all threads, user + system), seconds, from
/// `/proc/self/stat` (clock ticks of 1/100 s).
fn process_cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after_name = stat.rsplit(')').next().unwrap_or("");
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    // Fields 14 and 15 of proc(5), utime and stime, are 11 and 12 after the name.
    let ticks: f64 = fields[11..13]
        .iter()
        .filter_map(|x| x.parse::<f64>().ok())
        .sum();
    ticks / 100.0
}

/// Median wall time and mean process CPU time of `RUNS` runs, seconds.
fn median_seconds(mut f: impl FnMut()) -> (f64, f64) {
    f(); // warm-up
    let cpu0 = process_cpu_seconds();
    let mut t: Vec<f64> = (0..RUNS)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .collect();
    let cpu = (process_cpu_seconds() - cpu0) / RUNS as f64;
    t.sort_by(f64::total_cmp);
    (t[RUNS / 2], cpu)
}

/// One frame's CSR cotangent stiffness `(indptr, indices, values)` and lumped mass.
struct FrameOperator {
    indptr: Vec<usize>,
    indices: Vec<u32>,
    values: Vec<f64>,
    mass: Vec<f64>,
}

impl FrameOperator {
    /// Stored entries, checked against the space-time pattern's spatial part.
    fn nnz(&self) -> usize {
        assert_eq!(self.indptr.len(), self.mass.len() + 1);
        assert_eq!(self.indices.len(), self.values.len());
        self.values.len()
    }
}

/// The baseline: cotangent matrix from triplets and barycentric mass of one frame.
fn per_frame_baseline(v: usize, tris: &[[u32; 3]], p: &[Vec3]) -> FrameOperator {
    let mut triplets: Vec<(u32, u32, f64)> = Vec::with_capacity(12 * tris.len());
    let mut mass = vec![0.0; v];
    for t in tris {
        let q = t.map(|i| p[i as usize]);
        let twice_area = {
            let n = cross(sub(q[1], q[0]), sub(q[2], q[0]));
            dot(n, n).sqrt()
        };
        for c in 0..3 {
            let (i, j) = (t[(c + 1) % 3], t[(c + 2) % 3]);
            let (a, b) = (sub(q[(c + 1) % 3], q[c]), sub(q[(c + 2) % 3], q[c]));
            let w = 0.5 * dot(a, b) / twice_area;
            triplets.extend_from_slice(&[(i, j, w), (j, i, w), (i, i, -w), (j, j, -w)]);
        }
        for &i in t {
            mass[i as usize] += twice_area / 6.0;
        }
    }
    // setFromTriplets: bucket by row, then sort each row and sum duplicates.
    let mut counts = vec![0usize; v + 1];
    for &(r, _, _) in &triplets {
        counts[r as usize + 1] += 1;
    }
    for i in 0..v {
        counts[i + 1] += counts[i];
    }
    let mut fill = counts.clone();
    let mut bucket = vec![(0u32, 0.0f64); triplets.len()];
    for &(r, c, w) in &triplets {
        bucket[fill[r as usize]] = (c, w);
        fill[r as usize] += 1;
    }
    let mut indptr = Vec::with_capacity(v + 1);
    let mut indices = Vec::with_capacity(triplets.len() / 2);
    let mut values = Vec::with_capacity(triplets.len() / 2);
    indptr.push(0);
    for i in 0..v {
        let row = &mut bucket[counts[i]..counts[i + 1]];
        row.sort_unstable_by_key(|e| e.0);
        for &(c, w) in row.iter() {
            if indices.len() > indptr[i] && *indices.last().unwrap() == c {
                *values.last_mut().unwrap() += w;
            } else {
                indices.push(c);
                values.push(w);
            }
        }
        indptr.push(indices.len());
    }
    FrameOperator {
        indptr,
        indices,
        values,
        mass,
    }
}

fn baseline(seq: &MeshSequence) -> Vec<FrameOperator> {
    let tris = seq.connectivity().triangles();
    (0..seq.n_frames())
        .map(|k| per_frame_baseline(seq.n_vertices(), tris, seq.frame(k)))
        .collect()
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("thread pool")
        .install(f)
}

fn data_dir() -> PathBuf {
    std::env::var_os("MESHSEQ_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data"))
}

fn main() {
    let dir = data_dir();
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average at start: {}", load.trim());
    println!(
        "| sequence | V | K | nnz | 3D+t, 1 thread: wall / CPU | 3D+t, 2 threads: wall | Mnnz/s (1 / 2 threads, wall) | baseline, 1 thread: wall / CPU | 3D+t / baseline (1 thread CPU) | 2-thread speed-up (wall) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for name in ["elastic-cow", "samba", "horse-gallop"] {
        let path = dir.join(name);
        if !path.is_dir() {
            eprintln!("skipping {name}: {} not found", path.display());
            continue;
        }
        let seq = Arc::new(
            meshseq::io::read_obj_sequence(&path, None, SequenceOptions::default()).expect("load"),
        );
        let opts = LaplacianOptions::default();
        let nnz = Laplacian::new(seq.clone(), &opts)
            .expect("assembly")
            .stiffness()
            .nnz();
        // The baseline builds the same spatial blocks: K (V + 2E) entries.
        let spatial: usize = baseline(&seq).iter().map(FrameOperator::nnz).sum();
        let (v, e, k) = (
            seq.n_vertices(),
            seq.connectivity().n_edges(),
            seq.n_frames(),
        );
        assert_eq!(spatial, k * (v + 2 * e));
        let assemble = || {
            drop(std::hint::black_box(
                Laplacian::new(seq.clone(), &opts).unwrap(),
            ))
        };
        let (t1, c1) = in_pool(1, || median_seconds(assemble));
        let (t2, _) = in_pool(2, || median_seconds(assemble));
        let (tb, cb) = in_pool(1, || {
            median_seconds(|| drop(std::hint::black_box(baseline(&seq))))
        });
        println!(
            "| {name} | {} | {} | {nnz} | {:.0} / {:.0} ms | {:.0} ms | {:.1} / {:.1} | {:.0} / {:.0} ms | {:.2} | {:.2} |",
            seq.n_vertices(),
            seq.n_frames(),
            1e3 * t1,
            1e3 * c1,
            1e3 * t2,
            nnz as f64 / t1 / 1e6,
            nnz as f64 / t2 / 1e6,
            1e3 * tb,
            1e3 * cb,
            c1 / cb,
            t1 / t2
        );
    }
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("load average at end: {}", load.trim());
}
