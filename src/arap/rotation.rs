//! Best-fitting rotations (the ARAP local step, SPEC §6): for a covariance
//! `S = sum_b w_ab (X_a - X_b)(X'_a - X'_b)^T` (`N x N`, `N` = 3 or 4) the
//! rotation `R` in SO(N) maximising `tr(R S)`, i.e. `R = V U^T` from the SVD
//! `S = U Sigma V^T` with the column of `U` for the smallest singular value
//! flipped when `det(V U^T) < 0`.
//!
//! Why not nalgebra's SVD: the 4x4 fit runs once per space-time vertex per
//! iteration, and nalgebra's general SVD plus the fix costs ~1.3 µs. Here a
//! one-sided (Hestenes) Jacobi SVD works on the columns of `S V` directly, so
//! it never squares the condition number (as an eigen-decomposition of
//! `S^T S` would) and it can be warm-started from the previous fit's `V`: after
//! the first ARAP iteration `S V_prev` is almost column-orthogonal and one or
//! two sweeps suffice.
//!
//! The reflection fix needs no determinant test: `V` is a product of plane
//! rotations (det +1), and the column of `U` for the smallest singular value
//! is rebuilt as the normalised cofactor vector of the others, which is the
//! unit vector completing them to det(U) = +1. When `det(S) > 0` that is the
//! SVD's own column, when `det(S) < 0` its negation (the fix), and when the
//! smallest singular value is zero it is the only choice that is a rotation —
//! so rank `N-1` input (a planar one-ring) is handled exactly, not as a special
//! case. Only rank `<= N-2`, where the best rotation is not unique, or a
//! Jacobi run that fails to converge falls back to nalgebra's SVD.
//!
//! Every fit is bounded: the covariance is first brought to a unit scale by
//! a power of two (exact; the best rotation of `c S` is that of `S` for any
//! `c > 0`), so that neither Jacobi nor the fallback squares entries into
//! overflow, and the fallback SVD has an iteration limit. A covariance that
//! is not finite, or a fallback that does not converge, gives a matrix of NaN:
//! the solver's result is then not finite, which the callers report as an
//! error ([`ErrorKind::NonFiniteResult`](crate::ErrorKind)), never as a result.
//!
//! Everything is sequential arithmetic on fixed-size arrays: the same input
//! (and warm start) gives the same bits on any thread.

/// A square matrix as `N` rows of `N` entries (row-major): `m[r][c]`.
pub type Mat<const N: usize> = [[f64; N]; N];

/// Columns are orthogonal when `|a_i . a_j| <= ORTHOGONALITY * |a_i| |a_j|`.
/// A few ulps: the fitted rotation is then accurate to rounding.
const ORTHOGONALITY: f64 = 4.0 * f64::EPSILON;

/// A sweep whose rotation angles all have `|tan| <= FINAL_TURN` ends the
/// iteration: the products of column pairs it leaves are of the order of the
/// squared angles, below [`ORTHOGONALITY`].
const FINAL_TURN: f64 = 1e-9;

/// `|zeta|` from which the rotation angle is computed by its series (see
/// [`orthogonalise_pair`]).
const SMALL_ANGLE_ZETA: f64 = 1e4;

/// Sweeps before giving up on Jacobi and using the fallback. A cold start
/// converges in 5–7 sweeps for N = 4 (quadratic convergence), so 30 means
/// something pathological (NaN, overflow).
const MAX_SWEEPS: usize = 30;

/// Iteration limit of the fallback SVD (nalgebra's implicit QR; a 4x4 needs
/// a few per singular value).
const MAX_SVD_ITERATIONS: usize = 1000;

/// Covariances whose largest entry lies outside `[2^-SCALE_EXPONENT,
/// 2^SCALE_EXPONENT]` are rescaled by a power of two before the fit (inside
/// it nothing is done, so ordinary fits keep their bits).
const SCALE_EXPONENT: i32 = 200;

/// Second-smallest singular value below this fraction of the largest: the
/// rank is `<= N-2`, the best rotation is not unique, use the fallback.
const RANK_TOLERANCE: f64 = 1e-12;

/// The identity matrix.
pub fn identity<const N: usize>() -> Mat<N> {
    let mut m = [[0.0; N]; N];
    for (r, row) in m.iter_mut().enumerate() {
        row[r] = 1.0;
    }
    m
}

/// The rotation `R` (row-major, SO(N)) maximising `tr(R s)` for a covariance
/// `s` (row-major `N x N`).
///
/// `warm` holds the right singular vectors `V` of a previous, similar fit
/// (column `j` is `warm[.][j]`; the identity for a cold start; it must be a
/// rotation) and is overwritten with this fit's `V`. The result does not
/// depend on the warm start beyond rounding; `s = 0` gives the identity.
///
/// Bounded: a non-finite `s`, or a fallback SVD that does not converge
/// within its iteration limit, gives a matrix of NaN (and resets `warm`).
pub fn best_rotation<const N: usize>(s: &Mat<N>, warm: &mut Mat<N>) -> Mat<N> {
    let Some(s) = unit_scale(s) else {
        *warm = identity();
        return nan();
    };
    match jacobi_rotation(&s, warm) {
        Some(r) => r,
        None => {
            *warm = identity();
            svd_rotation(&s)
        }
    }
}

/// A matrix of NaN: the result of a fit that failed.
fn nan<const N: usize>() -> Mat<N> {
    [[f64::NAN; N]; N]
}

/// `s` times a power of two bringing its largest entry near 1 when it is far
/// from it (`s` itself otherwise); `None` when an entry is not finite.
fn unit_scale<const N: usize>(s: &Mat<N>) -> Option<Mat<N>> {
    // The largest biased exponent field of the entries (NaN and inf have
    // the largest one, 0x7ff), and whether any entry is not finite.
    let mut field = 0u64;
    for x in s.iter().flatten() {
        field = field.max((x.to_bits() >> 52) & 0x7ff);
    }
    if field == 0x7ff {
        return None;
    }
    // A normal largest entry lies in [2^e, 2^(e+1)), e = field - 1023.
    if field != 0 && (field as i32 - 1023).abs() <= SCALE_EXPONENT {
        return Some(*s);
    }
    let largest = s.iter().flatten().map(|x| x.abs()).fold(0.0, f64::max);
    if largest == 0.0 {
        return Some(*s);
    }
    let exponent = largest.log2().floor() as i32;
    // Two steps, each an exact power of two in range (the largest entry of a
    // subnormal matrix needs up to 2^1074).
    let half = 2f64.powi(-exponent / 2);
    let rest = 2f64.powi(-exponent - (-exponent / 2));
    Some(s.map(|row| row.map(|x| x * half * rest)))
}

/// The reference method: nalgebra's SVD `s = U Sigma V^T`, `R = V U^T`, and
/// if `det(R) < 0` the column of `U` for the smallest singular value negated.
/// Exact but slow; used as the fallback and in tests and benchmarks.
/// Bounded: not converged within its iteration limit (or `s` not finite),
/// it gives a matrix of NaN.
pub fn svd_rotation<const N: usize>(s: &Mat<N>) -> Mat<N> {
    let Some(s) = unit_scale(s) else {
        return nan();
    };
    let m = nalgebra::DMatrix::from_fn(N, N, |r, c| s[r][c]);
    let Some(svd) = m.try_svd(true, true, 5.0 * f64::EPSILON, MAX_SVD_ITERATIONS) else {
        return nan();
    };
    let (Some(mut u), Some(v_t)) = (svd.u, svd.v_t) else {
        return nan();
    };
    let v = v_t.transpose();
    if (&v * u.transpose()).determinant() < 0.0 {
        let smallest = (0..N)
            .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
            .unwrap_or(N - 1);
        u.column_mut(smallest).neg_mut();
    }
    let r = v * u.transpose();
    let mut out = [[0.0; N]; N];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = r[(i, j)];
        }
    }
    out
}

/// One-sided Jacobi SVD of `s` started from `warm` (updated to the new `V`),
/// then `R = V U^T` with the smallest column of `U` completed by cofactors.
/// `None` when the rank is `<= N-2`, the input is not finite, or Jacobi did
/// not converge.
fn jacobi_rotation<const N: usize>(s: &Mat<N>, warm: &mut Mat<N>) -> Option<Mat<N>> {
    // Columns: a[j] = (S V)[.][j], v[j] = V[.][j].
    let mut v: [[f64; N]; N] = transpose(warm);
    let mut a = [[0.0; N]; N];
    for (aj, vj) in a.iter_mut().zip(&v) {
        *aj = mat_vec(s, vj);
    }
    if a.iter().flatten().all(|&x| x == 0.0) {
        return Some(identity());
    }
    if !a.iter().flatten().all(|x| x.is_finite()) {
        return None;
    }
    // Squared column norms, kept up to date through the rotations (exactly
    // as in Rutishauser's formulation) and refreshed once per sweep.
    let mut sq: [f64; N] = std::array::from_fn(|j| dot(&a[j], &a[j]));
    let mut converged = false;
    for _ in 0..MAX_SWEEPS {
        // Largest |tan| of this sweep's rotation angles (0: none needed).
        let largest_turn = sweep(&mut a, &mut v, &mut sq);
        sq = std::array::from_fn(|j| dot(&a[j], &a[j]));
        // Jacobi converges quadratically: after a sweep of angles below
        // FINAL_TURN what is left is below the orthogonality threshold, so
        // the sweep that would only confirm it is skipped.
        if largest_turn <= FINAL_TURN {
            converged = true;
            break;
        }
    }
    if !converged {
        return None;
    }
    let norms: [f64; N] = sq.map(f64::sqrt);
    let smallest = argmin(&norms);
    let largest = norms.iter().copied().fold(0.0, f64::max);
    let second_smallest = (0..N)
        .filter(|&j| j != smallest)
        .map(|j| norms[j])
        .fold(f64::INFINITY, f64::min);
    // (Written so that NaN norms also take the fallback.)
    if second_smallest.is_nan() || second_smallest <= RANK_TOLERANCE * largest {
        return None;
    }
    let mut u = [[0.0; N]; N];
    for j in (0..N).filter(|&j| j != smallest) {
        u[j] = a[j].map(|x| x / norms[j]);
    }
    u[smallest] = completing_column(&u, smallest);
    *warm = transpose(&v);
    // R = V U^T = sum_j v_j u_j^T.
    let mut r = [[0.0; N]; N];
    for (row, rrow) in r.iter_mut().enumerate() {
        for (col, x) in rrow.iter_mut().enumerate() {
            *x = (0..N).map(|j| v[j][row] * u[j][col]).sum();
        }
    }
    Some(r)
}

/// One sweep over the column pairs; returns the largest `|tan|` of its
/// rotation angles (0: none needed). For N = 4 in parallel ordering:
/// consecutive pairs (0,1),(2,3) etc. touch different columns, so the CPU
/// overlaps their (latency-bound: div, sqrt, div) rotation angles (measured
/// ~25% faster). Written out pair by pair so that every column index is a
/// constant and the columns stay in registers.
#[inline(always)]
fn sweep<const N: usize>(a: &mut [[f64; N]; N], v: &mut [[f64; N]; N], sq: &mut [f64; N]) -> f64 {
    let mut turn = |i, j| orthogonalise_pair(a, v, sq, i, j);
    match N {
        3 => turn(0, 1).max(turn(0, 2)).max(turn(1, 2)),
        4 => {
            let t = turn(0, 1).max(turn(2, 3));
            let t = t.max(turn(0, 2)).max(turn(1, 3));
            t.max(turn(0, 3)).max(turn(1, 2))
        }
        _ => unimplemented!("best rotations are implemented for N = 3 and 4"),
    }
}

/// One Jacobi rotation making columns `i` and `j` of `a` orthogonal (applied
/// to `v` too; `sq` holds the squared column norms). Returns `|tan|` of the
/// rotation angle, 0 when the pair was orthogonal already.
#[inline(always)]
fn orthogonalise_pair<const N: usize>(
    a: &mut [[f64; N]; N],
    v: &mut [[f64; N]; N],
    sq: &mut [f64; N],
    i: usize,
    j: usize,
) -> f64 {
    let (alpha, beta) = (sq[i], sq[j]);
    let gamma = dot(&a[i], &a[j]);
    if gamma * gamma <= ORTHOGONALITY * ORTHOGONALITY * (alpha * beta) {
        return 0.0;
    }
    // Rutishauser's stable formulas: t = tan of the smaller rotation angle,
    // c = cos. The divisions and square roots form a latency chain that
    // dominates a warm fit, whose angles are mostly tiny: for |zeta| >= 1e4,
    // with u = 1/zeta, t = u / (1 + sqrt(1 + u^2)) = u/2 (1 - u^2/4) and
    // c = 1 - t^2/2 to full precision (the next terms are below 1e-16
    // relative), one division in all.
    let (t, c) = if (beta - alpha).abs() >= SMALL_ANGLE_ZETA * (2.0 * gamma).abs() {
        let u = 2.0 * gamma / (beta - alpha);
        let t = 0.5 * u * (1.0 - 0.25 * u * u);
        (t, 1.0 - 0.5 * t * t)
    } else {
        let zeta = (beta - alpha) / (2.0 * gamma);
        let t = zeta.signum() / (zeta.abs() + (1.0 + zeta * zeta).sqrt());
        (t, 1.0 / (1.0 + t * t).sqrt())
    };
    let s = c * t;
    rotate(&mut a[..], i, j, c, s);
    rotate(&mut v[..], i, j, c, s);
    sq[i] = alpha - t * gamma;
    sq[j] = beta + t * gamma;
    t.abs()
}

/// Columns `(x_i, x_j) <- (c x_i - s x_j, s x_i + c x_j)`.
#[inline]
fn rotate<const N: usize>(cols: &mut [[f64; N]], i: usize, j: usize, c: f64, s: f64) {
    let (xi, xj) = (cols[i], cols[j]);
    cols[i] = std::array::from_fn(|r| c * xi[r] - s * xj[r]);
    cols[j] = std::array::from_fn(|r| s * xi[r] + c * xj[r]);
}

/// The unit vector completing the orthonormal columns `u[j]`, `j != m`, to a
/// matrix of determinant +1: the cofactors of column `m` (they do not depend
/// on column `m` itself), normalised.
fn completing_column<const N: usize>(u: &[[f64; N]; N], m: usize) -> [f64; N] {
    let mut c = [0.0; N];
    for (row, cr) in c.iter_mut().enumerate() {
        *cr = cofactor(u, row, m);
    }
    let n = dot(&c, &c).sqrt();
    c.map(|x| x / n)
}

/// Cofactor `(-1)^(row+col) det(minor)` of the matrix whose column `j` is
/// `cols[j]`, i.e. entry `(r, j)` is `cols[j][r]`.
fn cofactor<const N: usize>(cols: &[[f64; N]; N], row: usize, col: usize) -> f64 {
    let mut minor = [[0.0; 3]; 3];
    let mut size = 0;
    for (mi, r) in (0..N).filter(|&r| r != row).enumerate() {
        let mut mj = 0;
        for (j, cj) in cols.iter().enumerate() {
            if j != col {
                minor[mi][mj] = cj[r];
                mj += 1;
            }
        }
        size = mi + 1;
    }
    let d = match size {
        1 => minor[0][0],
        2 => minor[0][0] * minor[1][1] - minor[0][1] * minor[1][0],
        _ => {
            minor[0][0] * (minor[1][1] * minor[2][2] - minor[1][2] * minor[2][1])
                - minor[0][1] * (minor[1][0] * minor[2][2] - minor[1][2] * minor[2][0])
                + minor[0][2] * (minor[1][0] * minor[2][1] - minor[1][1] * minor[2][0])
        }
    };
    if (row + col) % 2 == 0 { d } else { -d }
}

#[inline]
fn dot<const N: usize>(x: &[f64; N], y: &[f64; N]) -> f64 {
    let mut s = 0.0;
    for r in 0..N {
        s += x[r] * y[r];
    }
    s
}

#[inline]
fn mat_vec<const N: usize>(m: &Mat<N>, x: &[f64; N]) -> [f64; N] {
    std::array::from_fn(|r| dot(&m[r], x))
}

fn transpose<const N: usize>(m: &Mat<N>) -> Mat<N> {
    std::array::from_fn(|r| std::array::from_fn(|c| m[c][r]))
}

fn argmin<const N: usize>(x: &[f64; N]) -> usize {
    let mut best = 0;
    for j in 1..N {
        if x[j] < x[best] {
            best = j;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator (tests must not depend on a crate).
    struct Lcg(u64);
    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        }
        fn mat<const N: usize>(&mut self) -> Mat<N> {
            std::array::from_fn(|_| std::array::from_fn(|_| self.next()))
        }
    }

    fn max_diff<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> f64 {
        a.iter()
            .flatten()
            .zip(b.iter().flatten())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    fn mul<const N: usize>(a: &Mat<N>, b: &Mat<N>) -> Mat<N> {
        std::array::from_fn(|r| std::array::from_fn(|c| (0..N).map(|k| a[r][k] * b[k][c]).sum()))
    }

    fn det<const N: usize>(m: &Mat<N>) -> f64 {
        nalgebra::DMatrix::from_fn(N, N, |r, c| m[r][c]).determinant()
    }

    fn trace_rs<const N: usize>(r: &Mat<N>, s: &Mat<N>) -> f64 {
        (0..N).map(|i| mul(r, s)[i][i]).sum()
    }

    /// `sigma_1 / (sigma_{N-1} + sigma_N)`.
    fn condition<const N: usize>(s: &Mat<N>) -> f64 {
        let mut sv: Vec<f64> = nalgebra::DMatrix::from_fn(N, N, |r, c| s[r][c])
            .singular_values()
            .iter()
            .copied()
            .collect();
        sv.sort_by(f64::total_cmp);
        sv[N - 1] / (sv[0] + sv[1])
    }

    /// First-order optimality: `R S = V Sigma' V^T` is symmetric, so its skew
    /// part measures the error of `R` (times `|S|`).
    fn assert_optimal<const N: usize>(r: &Mat<N>, s: &Mat<N>) {
        let rs = mul(r, s);
        let scale = s.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
        let skew = max_diff(&rs, &transpose(&rs));
        let tol = 1e-14 * condition(s) * scale;
        assert!(skew <= tol, "skew(RS) = {skew:e} > {tol:e}");
    }

    fn assert_rotation<const N: usize>(r: &Mat<N>) {
        let rrt = mul(r, &transpose(r));
        assert!(max_diff(&rrt, &identity()) < 1e-13, "not orthogonal: {r:?}");
        assert!((det(r) - 1.0).abs() < 1e-13, "det {}", det(r));
    }

    fn check_random<const N: usize>(seed: u64) {
        let mut g = Lcg(seed);
        let mut reflections = 0;
        for _ in 0..2000 {
            let s: Mat<N> = g.mat();
            reflections += (det(&s) < 0.0) as usize;
            let mut warm = identity();
            let r = best_rotation(&s, &mut warm);
            assert_rotation(&r);
            let reference = svd_rotation(&s);
            // The fit is unique for full-rank input; its conditioning is
            // sigma_1 / (sigma_{N-1} + sigma_N) (that of the polar factor).
            // nalgebra's SVD (5 eps convergence) is itself off by up to
            // ~1e-12 here; ours is checked to rounding by the skew part of
            // R S below (~1e-16).
            let tol = 1e-10 * condition(&s);
            let d = max_diff(&r, &reference);
            assert!(d < tol, "{s:?}: {r:?} vs {reference:?}: {d} > {tol}");
            assert_optimal(&r, &s);
            assert!(trace_rs(&r, &s) >= trace_rs(&reference, &s) - 1e-12);
        }
        assert!(reflections > 500, "the sample must contain reflections");
    }

    #[test]
    fn random_matrices_match_nalgebra() {
        check_random::<3>(1);
        check_random::<4>(2);
    }

    #[test]
    fn reflections_are_fixed() {
        // A pure reflection: the best rotation flips the smallest direction.
        let mut s: Mat<4> = identity();
        s[3][3] = -0.5;
        let r = best_rotation(&s, &mut identity());
        assert_rotation(&r);
        assert!(max_diff(&r, &identity()) < 1e-15, "{r:?}");
        let mut s3: Mat<3> = identity();
        s3[0][0] = -1.0;
        s3[1][1] = 2.0;
        s3[2][2] = 3.0;
        // Flipping the smallest singular value (1, on the x axis) gives I.
        let r3 = best_rotation(&s3, &mut identity());
        assert!(max_diff(&r3, &identity()) < 1e-15, "{r3:?}");
    }

    #[test]
    fn rank_deficient_matrices() {
        let mut g = Lcg(7);
        for _ in 0..500 {
            // Rank N-1 (a planar one-ring): the best rotation is still unique.
            let x: Mat<4> = g.mat();
            let y: Mat<4> = g.mat();
            let mut s: Mat<4> = [[0.0; 4]; 4];
            for k in 0..3 {
                for r in 0..4 {
                    for c in 0..4 {
                        s[r][c] += x[k][r] * y[k][c];
                    }
                }
            }
            let r = best_rotation(&s, &mut identity());
            assert_rotation(&r);
            let reference = svd_rotation(&s);
            let tol = 1e-10 * condition(&s);
            assert!(max_diff(&r, &reference) < tol, "{r:?} vs {reference:?}");
            assert_optimal(&r, &s);
            // Rank 1: not unique, but optimal.
            let mut s1: Mat<4> = [[0.0; 4]; 4];
            for r in 0..4 {
                for c in 0..4 {
                    s1[r][c] = x[0][r] * y[0][c];
                }
            }
            let r1 = best_rotation(&s1, &mut identity());
            assert_rotation(&r1);
            let t_ref = trace_rs(&svd_rotation(&s1), &s1);
            assert!((trace_rs(&r1, &s1) - t_ref).abs() < 1e-12 * t_ref.abs().max(1.0));
        }
        // Zero covariance: identity.
        assert_eq!(best_rotation(&[[0.0; 4]; 4], &mut identity()), identity());
    }

    #[test]
    fn warm_start_gives_the_same_rotation() {
        let mut g = Lcg(11);
        for _ in 0..500 {
            let s: Mat<4> = g.mat();
            let mut warm = identity();
            let cold = best_rotation(&s, &mut warm);
            // Perturb S slightly and refit from the previous V, as ARAP does.
            let mut s2 = s;
            for row in s2.iter_mut() {
                for x in row.iter_mut() {
                    *x += 1e-3 * g.next();
                }
            }
            let warm_fit = best_rotation(&s2, &mut warm);
            let cold_fit = best_rotation(&s2, &mut identity());
            let tol = 1e-13 * condition(&s2);
            assert!(max_diff(&warm_fit, &cold_fit) < tol);
            assert_optimal(&warm_fit, &s2);
            assert!(max_diff(&cold, &svd_rotation(&s)) < 1e-12 * condition(&s));
        }
    }

    #[test]
    fn same_input_same_bits() {
        let mut g = Lcg(5);
        let s: Mat<4> = g.mat();
        let a = best_rotation(&s, &mut identity());
        let b = best_rotation(&s, &mut identity());
        assert_eq!(a, b);
    }

    #[test]
    fn extreme_scales_give_the_unit_scale_rotation_and_non_finite_input_nan() {
        let mut g = Lcg(17);
        for _ in 0..50 {
            let s: Mat<4> = g.mat();
            let r = best_rotation(&s, &mut identity());
            // 2^-1070 (subnormal entries) .. 2^1000: the same rotation; scales
            // off by a power of two from 1 in 2^-200..2^200 keep the same bits.
            for e in [-1070, -600, -201, 150, 333, 1000] {
                let c = 2f64.powi(e / 2) * 2f64.powi(e - e / 2);
                let scaled = s.map(|row| row.map(|x| x * c));
                let rs = best_rotation(&scaled, &mut identity());
                // Subnormal entries keep few bits: compare with the fit of
                // what they hold, scaled back (exactly) to unit size.
                let held =
                    scaled.map(|row| row.map(|x| x * 2f64.powi(-e / 2) * 2f64.powi(-e + e / 2)));
                let expected = best_rotation(&held, &mut identity());
                assert!(
                    max_diff(&rs, &expected) < 1e-13 * condition(&held),
                    "scale 2^{e}"
                );
                if e.abs() <= 200 {
                    assert_eq!(rs, r, "scale 2^{e}");
                }
                let fallback = svd_rotation(&scaled);
                assert!(
                    max_diff(&fallback, &svd_rotation(&held)) < 1e-12 * condition(&held),
                    "scale 2^{e}"
                );
            }
            for bad in [f64::INFINITY, f64::NAN] {
                let mut t = s;
                t[1][2] = bad;
                let mut warm = identity();
                assert!(
                    best_rotation(&t, &mut warm)
                        .iter()
                        .flatten()
                        .all(|x| x.is_nan())
                );
                assert_eq!(warm, identity());
                assert!(svd_rotation(&t).iter().flatten().all(|x| x.is_nan()));
            }
        }
        // 1e100-sized covariances (handle targets of 1e100) return promptly.
        let s: Mat<3> =
            std::array::from_fn(|r| std::array::from_fn(|c| 1e100 * (r + 2 * c) as f64));
        let r = best_rotation(&s, &mut identity());
        assert!(r.iter().flatten().all(|x| x.is_finite()));
        assert!((det(&r) - 1.0).abs() < 1e-12);
    }
}
