//! Anderson acceleration of a fixed-point iteration `x <- G(x)` (Walker and
//! Ni's "type II" form, as used for geometry optimisation by Peng et al.,
//! "Anderson Acceleration for Geometry Optimization and Physics
//! Simulation", 2018).
//!
//! With the residual `f = G(x) - x`, the last `m` differences
//! `dG_j = g_j - g_(j-1)` and `dF_j = f_j - f_(j-1)` are kept; the
//! accelerated point is `g_k - dG theta` with `theta` minimising
//! `|f_k - dF theta|`. The caller decides whether to take it (the ARAP solver
//! takes it only when it lowers the objective, else the plain `g_k`, and then
//! [`Anderson::reset`]s).
//!
//! Vectors are flat `n`-vectors of the unknowns being iterated. Every
//! reduction is a sum over fixed-size chunks, so the result does not depend
//! on the thread count.

use std::collections::VecDeque;

use rayon::prelude::*;

/// Entries per parallel chunk of a dot product (fixed: the association of
/// the sum, hence its bits, does not depend on the thread count).
const DOT_CHUNK: usize = 4096;

/// Relative Tikhonov regularisation of the `m x m` normal equations, times
/// the mean of their diagonal: keeps a nearly rank-deficient history usable.
const REGULARISATION: f64 = 1e-10;

/// The history of an Anderson-accelerated iteration.
#[derive(Debug, Clone)]
pub(crate) struct Anderson {
    /// At most this many differences are kept (`m >= 1`).
    depth: usize,
    /// The previous `g` and `f`, the ends of the next difference.
    last: Option<(Vec<f64>, Vec<f64>)>,
    /// `(dG_j, dF_j)`, oldest first.
    differences: VecDeque<(Vec<f64>, Vec<f64>)>,
}

impl Anderson {
    /// An empty history keeping up to `depth` (>= 1) differences.
    pub(crate) fn new(depth: usize) -> Self {
        Anderson {
            depth: depth.max(1),
            last: None,
            differences: VecDeque::new(),
        }
    }

    /// Forgets everything (after a rejected step).
    pub(crate) fn reset(&mut self) {
        self.last = None;
        self.differences.clear();
    }

    /// Records `g = G(x)` and `f = g - x` of the current point and returns
    /// the accelerated point, or `None` while there is no difference yet or
    /// when the least-squares problem is not usable (not finite). `g`, `f`:
    /// `n` entries each, the same `n` at every call.
    pub(crate) fn step(&mut self, g: &[f64], f: &[f64]) -> Option<Vec<f64>> {
        if let Some((g0, f0)) = self.last.take() {
            if self.differences.len() == self.depth {
                self.differences.pop_front();
            }
            let dg = g.par_iter().zip(&g0).map(|(a, b)| a - b).collect();
            let df = f.par_iter().zip(&f0).map(|(a, b)| a - b).collect();
            self.differences.push_back((dg, df));
        }
        self.last = Some((g.to_vec(), f.to_vec()));
        if self.differences.is_empty() {
            return None;
        }
        let theta = self.coefficients(f)?;
        let mut x = g.to_vec();
        for ((dg, _), t) in self.differences.iter().zip(&theta) {
            x.par_iter_mut().zip(dg).for_each(|(xi, d)| *xi -= t * d);
        }
        x.iter().all(|v| v.is_finite()).then_some(x)
    }

    /// `theta` minimising `|f - dF theta|`, from the regularised normal
    /// equations `(dF^T dF + eps I) theta = dF^T f`.
    fn coefficients(&self, f: &[f64]) -> Option<Vec<f64>> {
        let m = self.differences.len();
        // Row-major m x m.
        let mut a = vec![0.0; m * m];
        let mut b = vec![0.0; m];
        for (i, (_, fi)) in self.differences.iter().enumerate() {
            b[i] = dot(fi, f);
            for (j, (_, fj)) in self.differences.iter().enumerate().take(i + 1) {
                let v = dot(fi, fj);
                a[i * m + j] = v;
                a[j * m + i] = v;
            }
        }
        let mean_diagonal = (0..m).map(|i| a[i * m + i]).sum::<f64>() / m as f64;
        if !(mean_diagonal.is_finite() && mean_diagonal > 0.0) {
            return None;
        }
        for i in 0..m {
            a[i * m + i] += REGULARISATION * mean_diagonal;
        }
        solve_spd(a, b)
    }
}

/// `sum a_i b_i` over fixed chunks.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let partial: Vec<f64> = a
        .par_chunks(DOT_CHUNK)
        .zip(b.par_chunks(DOT_CHUNK))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
        .collect();
    partial.iter().sum()
}

/// Solves the small symmetric positive definite system `a x = b` (`a`
/// row-major `m x m`) by Cholesky; `None` when a pivot is not positive or a
/// value not finite.
fn solve_spd(mut a: Vec<f64>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let m = b.len();
    // The lower factor L overwrites the lower triangle of `a`.
    for j in 0..m {
        let d = a[j * m + j] - (0..j).map(|k| a[j * m + k].powi(2)).sum::<f64>();
        if !(d.is_finite() && d > 0.0) {
            return None;
        }
        let d = d.sqrt();
        a[j * m + j] = d;
        for i in j + 1..m {
            let s = a[i * m + j] - (0..j).map(|k| a[i * m + k] * a[j * m + k]).sum::<f64>();
            a[i * m + j] = s / d;
        }
    }
    // L y = b, then L^T x = y.
    for i in 0..m {
        let s = b[i] - (0..i).map(|k| a[i * m + k] * b[k]).sum::<f64>();
        b[i] = s / a[i * m + i];
    }
    for i in (0..m).rev() {
        let s = b[i] - (i + 1..m).map(|k| a[k * m + i] * b[k]).sum::<f64>();
        b[i] = s / a[i * m + i];
    }
    b.iter().all(|v| v.is_finite()).then_some(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear contraction `G(x) = M x + c` (M diagonal, rates up to 0.99):
    /// the plain iteration needs hundreds of steps, the accelerated one few.
    fn run(depth: Option<usize>) -> (usize, Vec<f64>) {
        let n = 40;
        let rate: Vec<f64> = (0..n)
            .map(|i| 0.5 + 0.49 * i as f64 / (n - 1) as f64)
            .collect();
        let c: Vec<f64> = (0..n).map(|i| 1.0 + (i % 3) as f64).collect();
        let fixed: Vec<f64> = (0..n).map(|i| c[i] / (1.0 - rate[i])).collect();
        let g_of = |x: &[f64]| -> Vec<f64> { (0..n).map(|i| rate[i] * x[i] + c[i]).collect() };
        let mut x = vec![0.0; n];
        let mut aa = depth.map(Anderson::new);
        for it in 0..5000 {
            let err = x
                .iter()
                .zip(&fixed)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            if err < 1e-9 {
                return (it, x);
            }
            let g = g_of(&x);
            let f: Vec<f64> = g.iter().zip(&x).map(|(a, b)| a - b).collect();
            x = match aa.as_mut().and_then(|a| a.step(&g, &f)) {
                Some(accelerated) => accelerated,
                None => g,
            };
        }
        (5000, x)
    }

    #[test]
    fn acceleration_converges_where_the_plain_iteration_crawls() {
        let (plain, _) = run(None);
        let (accelerated, _) = run(Some(5));
        assert!(plain > 1000, "{plain}");
        assert!(accelerated < plain / 10, "{accelerated} vs {plain}");
    }

    #[test]
    fn the_small_solve_inverts_a_known_system() {
        // [[4, 2], [2, 3]] x = [2, 5]  ->  x = [-0.5, 2].
        let x = solve_spd(vec![4.0, 2.0, 2.0, 3.0], vec![2.0, 5.0]).unwrap();
        assert!(
            (x[0] + 0.5).abs() < 1e-15 && (x[1] - 2.0).abs() < 1e-15,
            "{x:?}"
        );
        assert!(solve_spd(vec![1.0, 2.0, 2.0, 1.0], vec![1.0, 1.0]).is_none());
    }

    #[test]
    fn the_first_step_is_plain_and_reset_forgets() {
        let mut aa = Anderson::new(3);
        assert!(aa.step(&[1.0, 2.0], &[0.5, 0.5]).is_none());
        assert!(aa.step(&[1.5, 2.5], &[0.25, 0.2]).is_some());
        aa.reset();
        assert!(aa.step(&[1.5, 2.5], &[0.25, 0.2]).is_none());
    }

    #[test]
    fn the_result_does_not_depend_on_the_thread_count() {
        let n = 3 * DOT_CHUNK + 17;
        let g: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
        let f: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos() * 1e-3).collect();
        let g2: Vec<f64> = g.iter().map(|v| v * 0.9 + 0.01).collect();
        let f2: Vec<f64> = f.iter().map(|v| v * 0.5).collect();
        let with = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    let mut aa = Anderson::new(5);
                    aa.step(&g, &f);
                    aa.step(&g2, &f2).unwrap()
                })
        };
        let one = with(1);
        let two = with(2);
        assert!(
            one.iter()
                .zip(&two)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }
}
