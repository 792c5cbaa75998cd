//! The library's pipeline from Rust, on a procedural bar (no input files):
//! sequence -> space-time Laplacian -> a factorised solve -> a space-time
//! ARAP edit, printing what each step gives.
//!
//! Run with `cargo run --release --example pipeline`.

use std::sync::Arc;

use meshseq::{
    ArapOptions, ArapSession, BarShape, Diagonal, Factor, FactorOptions, KeyFrame, KeyFrameMethod,
    Laplacian, LaplacianOptions, SystemSpec,
};

fn main() -> Result<(), meshseq::Error> {
    // 1. A bar of 16 x 24 rings (386 vertices) bending through 90 degrees
    //    over 9 frames; frame times 0..8.
    let bar = BarShape::default();
    let seq = Arc::new(bar.bending_sequence(9, std::f64::consts::FRAC_PI_2)?);
    let (v, k) = (seq.n_vertices(), seq.n_frames());
    println!("sequence: V = {v}, F = {}, K = {k}", seq.n_triangles());

    // 2. The 3D+t operator at beta = 1: W (stiffness) and M (mass), n = V K.
    let lap = Laplacian::new(seq.clone(), &LaplacianOptions::default())?;
    let n = lap.n();
    let total_mass: f64 = lap.mass().iter().sum();
    println!(
        "operator: n = {n}, nnz(W) = {}, total mass (4D volume) = {total_mass:.6}",
        lap.stiffness().values().len()
    );

    // 3. One implicit smoothing step of the positions' x coordinate:
    //    (M - t W) x' = M x, i.e. (alpha M - W) x' = alpha M x with alpha = 1/t.
    let t = 1e-3;
    let spec = SystemSpec {
        stiffness: lap.stiffness(),
        mass: lap.mass(),
        alpha: 1.0 / t,
        diagonal: Diagonal::None,
        free: None,
        n_vertices: Some(v),
    };
    let factor = Factor::new(&spec, &FactorOptions::default())?;
    let x: Vec<f64> = seq.positions().iter().map(|p| p[0]).collect();
    let rhs: Vec<f64> = x.iter().zip(lap.mass()).map(|(x, m)| m * x / t).collect();
    let smoothed = factor.solve(&rhs, 1)?;
    let change = x
        .iter()
        .zip(&smoothed)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    println!(
        "factor: fill nnz(L) = {}; one smoothing step moves x by at most {change:.2e}",
        factor.fill()
    );

    // 4. Space-time ARAP: at frame 4, push the top cap sideways by 0.2 and
    //    hold the bottom cap; frames 0 and 8 (the window's ends) stay at rest.
    let key = 4;
    let frame = seq.frame(key);
    let (bottom, top) = (v as u32 - 2, v as u32 - 1);
    let mut target = frame[top as usize];
    target[0] += 0.2;
    let mut session = ArapSession::new(seq.clone(), ArapOptions::default())?;
    session.add_key_frame(KeyFrame::Handles {
        frame: key,
        handles: vec![(top, target), (bottom, frame[bottom as usize])],
        method: KeyFrameMethod::Arap,
    })?;
    let stats = session.deform(None)?;
    println!(
        "ARAP: {} iterations (converged: {}), constraint residual {:.2e}",
        stats.iterations, stats.converged, stats.constraint_residual
    );
    for kk in 0..k {
        let moved = seq
            .frame(kk)
            .iter()
            .zip(session.frame(kk))
            .map(|(a, b)| {
                ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
            })
            .sum::<f64>()
            / v as f64;
        println!("  frame {kk}: mean displacement {moved:.4}");
    }
    Ok(())
}
