//! The main job on built-in data: builds the procedural bending bar of the
//! paper's Fig. 3 (no input files) and prints what meshseq sees in it.
//!
//! Run with `cargo run --release --example bending_bar`.

use meshseq::BarShape;
use meshseq::geometry::{norm, sub};

fn main() -> Result<(), meshseq::Error> {
    let bar = BarShape::default();
    let n_frames = 9;
    let seq = bar.bending_sequence(n_frames, std::f64::consts::FRAC_PI_2)?;
    let c = seq.connectivity();
    println!("procedural bending bar (paper Fig. 3 style)");
    println!(
        "  V = {}, F = {}, K = {}, E = {}, boundary edges = {}",
        seq.n_vertices(),
        seq.n_triangles(),
        seq.n_frames(),
        c.n_edges(),
        c.n_boundary_edges()
    );
    let (lo, hi) = seq.bounding_box();
    println!(
        "  bounding box [{:.3}, {:.3}, {:.3}] .. [{:.3}, {:.3}, {:.3}], diagonal {:.4}",
        lo[0],
        lo[1],
        lo[2],
        hi[0],
        hi[1],
        hi[2],
        seq.bounding_box_diagonal()
    );
    println!("  frame  t    mean motion  max motion   (to the next frame)");
    for k in 0..n_frames - 1 {
        let (a, b) = (seq.frame(k), seq.frame(k + 1));
        let d: Vec<f64> = a.iter().zip(b).map(|(p, q)| norm(sub(*q, *p))).collect();
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let max = d.iter().fold(0.0f64, |m, &x| m.max(x));
        println!("  {k:>5}  {:<4} {mean:<12.5} {max:.5}", seq.times()[k]);
    }
    Ok(())
}
