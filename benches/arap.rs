//! ARAP benchmarks: rotation fitting (ns per 4x4 / 3x3 fit, ours vs
//! nalgebra's SVD). Run with `cargo bench --bench arap`.

use std::hint::black_box;
use std::time::Instant;

use meshseq::arap::rotation::{Mat, best_rotation, identity, svd_rotation};

/// Deterministic pseudo-random numbers in [-1, 1).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

/// Median over 7 runs of the ns per call of `f` over `inputs`.
fn ns_per_fit<const N: usize>(
    inputs: &[Mat<N>],
    mut f: impl FnMut(&Mat<N>, usize) -> Mat<N>,
) -> f64 {
    let runs = (0..7)
        .map(|_| {
            let t = Instant::now();
            for (i, s) in inputs.iter().enumerate() {
                black_box(f(black_box(s), i));
            }
            t.elapsed().as_secs_f64() * 1e9 / inputs.len() as f64
        })
        .collect();
    median(runs)
}

fn bench_rotations<const N: usize>() {
    let mut g = Lcg(42);
    let n = 20_000;
    let inputs: Vec<Mat<N>> = (0..n)
        .map(|_| std::array::from_fn(|_| std::array::from_fn(|_| g.next())))
        .collect();
    // Warm start as in ARAP: the previous fit of a slightly different matrix.
    let mut warm: Vec<Mat<N>> = vec![identity(); n];
    for (s, w) in inputs.iter().zip(&mut warm) {
        best_rotation(s, w);
    }
    let mut perturb = |eps: f64| -> Vec<Mat<N>> {
        inputs
            .iter()
            .map(|s| s.map(|row| row.map(|x| x + eps * g.next())))
            .collect()
    };
    let (early, late) = (perturb(1e-2), perturb(1e-6));
    let svd = ns_per_fit(&inputs, |s, _| svd_rotation(s));
    let cold = ns_per_fit(&inputs, |s, _| best_rotation(s, &mut identity()));
    let warmed = |inputs: &[Mat<N>]| {
        ns_per_fit(inputs, |s, i| {
            let mut w = warm[i];
            best_rotation(s, &mut w)
        })
    };
    let (early, late) = (warmed(&early), warmed(&late));
    println!(
        "rotation {N}x{N} (random S, ns per fit): nalgebra SVD + fix {svd:.0}; ours cold {cold:.0} \
         ({:.1}x faster), warm after a 1e-2 change {early:.0} ({:.1}x), after a 1e-6 change {late:.0} ({:.1}x)",
        svd / cold,
        svd / early,
        svd / late
    );
}

fn main() {
    bench_rotations::<3>();
    bench_rotations::<4>();
}
