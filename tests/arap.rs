//! Space-time ARAP editing (SPEC §6): the paper's behaviour on a bar and on
//! the shared data.

mod common;

use std::sync::Arc;

use meshseq::arap::{ArapOptions, ArapSession, ArapStats, KeyFrame, TimeMode};
use meshseq::geometry::{Vec3, norm, sub};
use meshseq::synthetic::BarShape;
use meshseq::{ErrorKind, MeshSequence};

/// The bar of the Fig. 3 experiment and its rest sequence of `k` copies.
fn bar(k: usize) -> (BarShape, Arc<MeshSequence>) {
    let shape = BarShape::default();
    (shape, Arc::new(shape.static_sequence(k).unwrap()))
}

/// Vertices whose rest height `y` satisfies `keep`.
fn vertices_where(seq: &MeshSequence, frame: usize, keep: impl Fn(Vec3) -> bool) -> Vec<u32> {
    (0..seq.n_vertices() as u32)
        .filter(|&i| keep(seq.frame(frame)[i as usize]))
        .collect()
}

/// Fig. 3 edit: bottom 15% of the bar outside the ROI, top 15% moved by
/// `shift` in x in the last frame.
fn fig3_session(seq: &Arc<MeshSequence>, options: ArapOptions, shift: f64) -> ArapSession {
    let last = seq.n_frames() - 1;
    let roi = vertices_where(seq, 0, |p| p[1] > 0.15);
    let handles = vertices_where(seq, last, |p| p[1] > 0.85)
        .into_iter()
        .map(|i| {
            let p = seq.frame(last)[i as usize];
            (i, [p[0] + shift, p[1], p[2]])
        })
        .collect();
    let mut s = ArapSession::new(seq.clone(), options).unwrap();
    s.set_region_of_interest(Some(&roi)).unwrap();
    s.set_key_frames(vec![KeyFrame::Handles {
        frame: last,
        handles,
    }])
    .unwrap();
    s
}

/// Mean displacement of frame `k` of the result from the rest frame.
fn mean_displacement(s: &ArapSession, k: usize) -> f64 {
    let rest = s.sequence().frame(k);
    let out = s.frame(k);
    rest.iter()
        .zip(out)
        .map(|(a, b)| norm(sub(*a, *b)))
        .sum::<f64>()
        / rest.len() as f64
}

fn print_stats(label: &str, st: &ArapStats) {
    println!(
        "{label}: {} iterations (converged {}), E {:.6e} -> {:.6e}, objective {:.6e} -> {:.6e}, \
         residual {:.2e}, drift {:.3e}, kappa {:.3e}, factor {:.3}s local {:.3}s global {:.3}s key {:.3}s",
        st.iterations,
        st.converged,
        st.energy[0],
        st.energy.last().unwrap(),
        st.objective[0],
        st.objective.last().unwrap(),
        st.constraint_residual,
        st.max_time_drift,
        st.kappa,
        st.factor_seconds,
        st.local_seconds,
        st.global_seconds,
        st.key_frame_seconds
    );
}

#[test]
fn fig3_middle_frame_follows_more_as_beta_shrinks() {
    let (_, seq) = bar(5);
    let mut ratios = Vec::new();
    for beta in [1000.0, 100.0, 10.0, 1.0, 0.1] {
        let options = ArapOptions {
            beta,
            ..ArapOptions::default()
        };
        let mut s = fig3_session(&seq, options, 0.3);
        let st = s.deform(None).unwrap();
        let ratio = mean_displacement(&s, 2) / mean_displacement(&s, 4);
        print_stats(&format!("beta {beta}"), &st);
        println!("beta {beta}: middle / key frame mean displacement = {ratio:.5}");
        ratios.push(ratio);
    }
    assert!(ratios.windows(2).all(|w| w[0] < w[1]), "{ratios:?}");
    assert!(ratios[0] < 1e-3, "{ratios:?}");
    assert!(ratios[4] > 0.3 && ratios[4] < 0.7, "{ratios:?}");
}
