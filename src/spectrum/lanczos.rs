//! Thick-restart block Lanczos on the shift-inverted operator
//! `T = (-W - sigma M)^-1 M` in the mass inner product, with the kernel of
//! `W` and converged Ritz vectors locked.
//!
//! With an M-orthonormal basis `V` (`n x m`) of a block Krylov space and
//! `Z = T V`, the Lanczos relation reads `T V = V H + P R E^T`: `H = V^T M Z`
//! (formed explicitly, symmetrised), `P R` the M-orthonormalised last block
//! of `Z` with the span of the locked vectors and of `V` removed, `E` the
//! last `b` columns of the identity. A Ritz pair `(theta, y = V s)` then has
//! `T y - theta y = P R s_last`, and since `(-W - lambda M) y =
//! -A (T y - theta y) / theta` for `lambda = sigma + 1 / theta`, its true
//! residual is `||A P R s_last||_{M^-1} / theta`: one product of `W` with the
//! block `P` and a `b x b` Gram matrix give the residual of every Ritz pair
//! without forming it. At a restart the best Ritz vectors are kept
//! (`V <- V S`, `H <- Theta`) and the next block is the `P` already
//! computed, which keeps the relation; only the last block of `Z` is stored.

use std::time::Instant;

use nalgebra::{DMatrix, SymmetricEigen};

use super::basis::{gram, orthonormalise, times};
use super::{DEFAULT_SHIFT_SCALE, SpectrumOptions, SpectrumProgress, SpectrumReport};
use crate::error::{Error, ErrorKind, Result};
use crate::factor::{Diagonal, Factor, SystemSpec};
use crate::sparse::CsrMatrix;

/// A column of a block is dependent when its M-norm falls below this
/// fraction of its norm before orthogonalisation.
const DROP: f64 = 1e-8;

pub(super) struct Output {
    pub eigenvalues: Vec<f64>,
    pub eigenvectors: Vec<f64>,
    pub report: SpectrumReport,
}

/// `max_u sum_v |W_uv| / m_u`.
fn lambda_bound(w: &CsrMatrix, mass: &[f64]) -> f64 {
    let p = w.pattern();
    (0..w.n())
        .map(|u| {
            let r = p.indptr()[u]..p.indptr()[u + 1];
            w.values()[r].iter().map(|x| x.abs()).sum::<f64>() / mass[u]
        })
        .fold(0.0, f64::max)
}

/// The M-normalised indicator vectors of the connected components of the
/// graph of non-zero off-diagonal entries of `w`, ordered by their smallest
/// unknown; column-major `n x c`, at most `limit` of them, and `c`.
fn kernel(w: &CsrMatrix, mass: &[f64], limit: usize) -> (Vec<f64>, usize) {
    let n = w.n();
    let p = w.pattern();
    let mut comp = vec![usize::MAX; n];
    let mut c = 0;
    let mut stack = Vec::new();
    for s in 0..n {
        if comp[s] != usize::MAX {
            continue;
        }
        comp[s] = c;
        stack.push(s);
        while let Some(u) = stack.pop() {
            for q in p.indptr()[u]..p.indptr()[u + 1] {
                let j = p.indices()[q] as usize;
                if j != u && w.values()[q] != 0.0 && comp[j] == usize::MAX {
                    comp[j] = c;
                    stack.push(j);
                }
            }
        }
        c += 1;
    }
    let kept = c.min(limit);
    let mut total = vec![0.0; kept];
    for (u, &cu) in comp.iter().enumerate() {
        if cu < kept {
            total[cu] += mass[u];
        }
    }
    let mut x = vec![0.0; n * kept];
    for (u, &cu) in comp.iter().enumerate() {
        if cu < kept {
            x[cu * n + u] = 1.0 / total[cu].sqrt();
        }
    }
    (x, c)
}

/// Deterministic pseudo-random numbers in `[-1, 1)` (xorshift).
struct Noise(u64);

impl Noise {
    fn column(&mut self, n: usize) -> Vec<f64> {
        (0..n)
            .map(|_| {
                let s = &mut self.0;
                *s ^= *s << 13;
                *s ^= *s >> 7;
                *s ^= *s << 17;
                (*s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
            })
            .collect()
    }
}

/// Eigen-decomposition of the symmetric `m x m` `h` (column-major): the
/// eigenvalues descending and the eigenvectors in the same order.
fn ritz(h: &[f64], m: usize) -> (Vec<f64>, Vec<f64>) {
    let e = SymmetricEigen::new(DMatrix::from_column_slice(m, m, h));
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| {
        e.eigenvalues[b]
            .total_cmp(&e.eigenvalues[a])
            .then(a.cmp(&b))
    });
    let theta = order.iter().map(|&i| e.eigenvalues[i]).collect();
    let mut s = Vec::with_capacity(m * m);
    for &i in &order {
        s.extend(e.eigenvectors.column(i).iter());
    }
    (theta, s)
}

/// The columns `cols` of the column-major `rows x _` matrix `s`.
fn select(s: &[f64], rows: usize, cols: &[usize]) -> Vec<f64> {
    let mut out = Vec::with_capacity(rows * cols.len());
    for &j in cols {
        out.extend_from_slice(&s[j * rows..(j + 1) * rows]);
    }
    out
}

struct Shifted<'a> {
    factor: Factor,
    mass: &'a [f64],
    solves: usize,
    seconds: f64,
}

impl Shifted<'_> {
    /// `T x = A^-1 M x` for `c` columns.
    fn apply(&mut self, x: &[f64], c: usize) -> Result<Vec<f64>> {
        let t = Instant::now();
        let n = self.mass.len();
        let mut rhs = x.to_vec();
        for col in rhs.chunks_exact_mut(n) {
            for (r, &m) in col.iter_mut().zip(self.mass) {
                *r *= m;
            }
        }
        let out = self.factor.solve(&rhs, c)?;
        self.solves += c;
        self.seconds += t.elapsed().as_secs_f64();
        Ok(out)
    }
}

pub(super) fn run(
    w: &CsrMatrix,
    mass: &[f64],
    n_vertices: Option<usize>,
    opts: &SpectrumOptions,
    mut progress: Option<&mut dyn FnMut(SpectrumProgress) -> bool>,
) -> Result<Output> {
    let start = Instant::now();
    let n = w.n();
    let k = opts.k;
    let b = opts.block_size;
    let bound = lambda_bound(w, mass);
    let sigma = opts.sigma.unwrap_or(if bound > 0.0 {
        -DEFAULT_SHIFT_SCALE * bound
    } else {
        -1.0
    });
    let mut report = SpectrumReport {
        sigma,
        lambda_bound: bound,
        ..Default::default()
    };
    // Locked vectors (n x nl) and their theta.
    let (mut x, kernel_dim) = kernel(w, mass, k);
    report.kernel_dimension = kernel_dim;
    let mut nl = kernel_dim.min(k);
    let mut theta_x = vec![1.0 / -sigma; nl];

    if nl < k {
        let t = Instant::now();
        let spec = SystemSpec {
            stiffness: w,
            mass,
            alpha: -sigma,
            diagonal: Diagonal::None,
            free: None,
            n_vertices,
        };
        let factor = match progress.as_mut() {
            Some(cb) => Factor::new_with_progress(&spec, &opts.factor, &mut |f| {
                cb(SpectrumProgress {
                    factor: Some(f),
                    steps: 0,
                    restarts: 0,
                    solves: 0,
                    converged: nl,
                    wanted: k,
                })
            })
            .map_err(|e| e.cancelled_in("spectrum"))?,
            None => Factor::new(&spec, &opts.factor)?,
        };
        report.factor_seconds = t.elapsed().as_secs_f64();
        let mut op = Shifted {
            factor,
            mass,
            solves: 0,
            seconds: 0.0,
        };
        let mut noise = Noise(0x2545_F491_4F6C_DD1D);
        let inv_mass: Vec<f64> = mass.iter().map(|m| 1.0 / m).collect();
        let mut basis_seconds = 0.0;

        // Room for the wanted pairs, a kept margin and two blocks.
        let m_max = |nl: usize| (2 * k + 2 * b).min(n - nl - 1);

        // Start: one random block, M-orthonormal against the locked vectors.
        let t = Instant::now();
        let mut v = Vec::new();
        for _ in 0..b {
            v.extend(noise.column(n));
        }
        orthonormalise(mass, &[(&x, nl)], &mut v, b, DROP, &mut |_| noise.column(n));
        basis_seconds += t.elapsed().as_secs_f64();
        // Only the last block of Z = T V is ever needed (for the next block).
        let mut z = op.apply(&v, b)?;
        let mut m = b;
        let mut h = gram(mass, &v, m, &z, m);
        symmetrise(&mut h, m);

        loop {
            let t = Instant::now();
            // The next block: the last block of Z, M-orthonormal to X and V.
            let mut p = z.clone();
            let r = orthonormalise(mass, &[(&x, nl), (&v, m)], &mut p, b, DROP, &mut |_| {
                noise.column(n)
            });
            let (theta, s) = ritz(&h, m);
            // The true residual of each Ritz pair, from the Lanczos relation:
            // (-W - lambda M) y = -A P (R s_last) / theta, so with G = (A P)^T
            // M^-1 (A P) its M^-1-norm is sqrt(c^T G c) / theta, c = R s_last.
            let mut ap = vec![0.0; n * b];
            w.mul_dense(&p, &mut ap, b)?;
            for (col, pc) in ap.chunks_exact_mut(n).zip(p.chunks_exact(n)) {
                for ((a, &x), &mu) in col.iter_mut().zip(pc).zip(mass) {
                    *a = -*a - sigma * mu * x;
                }
            }
            let g = gram(&inv_mass, &ap, b, &ap, b);
            let converged: Vec<bool> = (0..m)
                .map(|i| {
                    let si = &s[i * m + m - b..(i + 1) * m];
                    let c: Vec<f64> = (0..b)
                        .map(|row| (0..b).map(|col| r[col * b + row] * si[col]).sum::<f64>())
                        .collect();
                    let cgc: f64 = (0..b)
                        .map(|j| c[j] * (0..b).map(|q| g[j * b + q] * c[q]).sum::<f64>())
                        .sum();
                    theta[i] > 0.0
                        && cgc.max(0.0).sqrt() / theta[i]
                            <= opts.tolerance * bound.max(f64::MIN_POSITIVE)
                })
                .collect();
            // The k best of the locked and the Ritz values: how many of
            // the Ritz values are among them, and are they all converged?
            let need = k - nl;
            let leading = converged.iter().take(need).take_while(|&&c| c).count();
            basis_seconds += t.elapsed().as_secs_f64();
            report.steps += 1;
            if let Some(cb) = progress.as_mut() {
                let state = SpectrumProgress {
                    factor: None,
                    steps: report.steps,
                    restarts: report.restarts,
                    solves: op.solves,
                    converged: nl + leading,
                    wanted: k,
                };
                if !cb(state) {
                    return Err(Error::new(
                        ErrorKind::Cancelled,
                        "spectrum cancelled by the progress callback",
                    ));
                }
            }
            if m + b > m_max(nl) && report.restarts >= opts.max_restarts && leading < need {
                return Err(Error::new(
                    ErrorKind::NotConverged,
                    format!(
                        "the spectrum did not converge in max_restarts = {} restarts: {} of \
                         k = {k} pairs met tolerance {:e} ({} block steps, {} solves)",
                        opts.max_restarts,
                        nl + leading,
                        opts.tolerance,
                        report.steps,
                        op.solves
                    ),
                ));
            }
            if leading == need {
                let t = Instant::now();
                let idx: Vec<usize> = (0..need).collect();
                let y = times(n, &v, m, &select(&s, m, &idx), need);
                x.extend_from_slice(&y);
                theta_x.extend_from_slice(&theta[..need]);
                nl = k;
                report.converged = true;
                basis_seconds += t.elapsed().as_secs_f64();
                break;
            }
            let t = Instant::now();
            if m + b > m_max(nl) {
                report.restarts += 1;
                // Lock the converged among the wanted, keep the best of the rest.
                let lock: Vec<usize> = (0..need).filter(|&i| converged[i]).collect();
                let y = times(n, &v, m, &select(&s, m, &lock), lock.len());
                x.extend_from_slice(&y);
                theta_x.extend(lock.iter().map(|&i| theta[i]));
                nl += lock.len();
                let need = k - nl;
                let cap = m_max(nl);
                let keep_n = (need + b).max((need + cap) / 2).min(cap - 2 * b).min(m);
                let keep: Vec<usize> = (0..m).filter(|i| !lock.contains(i)).take(keep_n).collect();
                let sk = select(&s, m, &keep);
                v = times(n, &v, m, &sk, keep.len());
                m = keep.len();
                h = vec![0.0; m * m];
                for (j, &i) in keep.iter().enumerate() {
                    h[j * m + j] = theta[i];
                }
            }
            basis_seconds += t.elapsed().as_secs_f64();
            // Expand by the next block.
            let zp = op.apply(&p, b)?;
            let t = Instant::now();
            v.extend_from_slice(&p);
            z = zp;
            let m_new = m + b;
            let col = gram(mass, &v, m_new, &z, b);
            let mut h_new = vec![0.0; m_new * m_new];
            for j in 0..m {
                h_new[j * m_new..j * m_new + m].copy_from_slice(&h[j * m..(j + 1) * m]);
            }
            for jb in 0..b {
                for i in 0..m_new {
                    let g = col[jb * m_new + i];
                    h_new[(m + jb) * m_new + i] = g;
                    if i < m {
                        h_new[i * m_new + m + jb] = g;
                    }
                }
            }
            m = m_new;
            h = h_new;
            symmetrise(&mut h, m);
            basis_seconds += t.elapsed().as_secs_f64();
        }
        report.solves = op.solves;
        report.solve_seconds = op.seconds;
        report.basis_seconds = basis_seconds;
    }
    let _ = theta_x;

    // Final Rayleigh–Ritz with -W on the k locked vectors.
    let t = Instant::now();
    let (eigenvalues, eigenvectors, residuals, ortho) = finish(w, mass, &x, k, bound)?;
    report.residuals = residuals;
    report.orthonormality_error = ortho;
    if nl == k && report.steps == 0 {
        report.converged = true;
    }
    report.converged &= report.residuals.iter().all(|&r| r <= opts.tolerance);
    report.final_seconds = t.elapsed().as_secs_f64();
    report.total_seconds = start.elapsed().as_secs_f64();
    Ok(Output {
        eigenvalues,
        eigenvectors,
        report,
    })
}

fn symmetrise(h: &mut [f64], m: usize) {
    for j in 0..m {
        for i in 0..j {
            let a = 0.5 * (h[j * m + i] + h[i * m + j]);
            h[j * m + i] = a;
            h[i * m + j] = a;
        }
    }
}

type Final = (Vec<f64>, Vec<f64>, Vec<f64>, f64);

/// Rayleigh–Ritz with `-W` on the M-orthonormal `x` (`n x k`): ascending
/// eigenvalues, rotated vectors, relative true residuals and the
/// orthonormality error.
fn finish(w: &CsrMatrix, mass: &[f64], x: &[f64], k: usize, bound: f64) -> Result<Final> {
    let n = mass.len();
    let mut wx = vec![0.0; n * k];
    w.mul_dense(x, &mut wx, k)?;
    wx.iter_mut().for_each(|v| *v = -*v);
    let inv_mass: Vec<f64> = mass.iter().map(|m| 1.0 / m).collect();
    // G = X^T (-W) X = X^T M (M^-1 (-W X)).
    let mut minv_wx = wx.clone();
    for col in minv_wx.chunks_exact_mut(n) {
        for (v, im) in col.iter_mut().zip(&inv_mass) {
            *v *= im;
        }
    }
    let mut g = gram(mass, x, k, &minv_wx, k);
    symmetrise(&mut g, k);
    let (mut lam, s) = ritz(&g, k);
    lam.reverse();
    let mut s_asc = Vec::with_capacity(k * k);
    for j in (0..k).rev() {
        s_asc.extend_from_slice(&s[j * k..(j + 1) * k]);
    }
    let phi = times(n, x, k, &s_asc, k);
    let wphi = times(n, &wx, k, &s_asc, k);
    let scale = bound.max(f64::MIN_POSITIVE);
    let residuals = (0..k)
        .map(|i| {
            let (p, q) = (&phi[i * n..(i + 1) * n], &wphi[i * n..(i + 1) * n]);
            let sq: f64 = (0..n)
                .map(|u| {
                    let r = q[u] - lam[i] * mass[u] * p[u];
                    r * r * inv_mass[u]
                })
                .sum();
            sq.sqrt() / scale
        })
        .collect();
    let gm = gram(mass, &phi, k, &phi, k);
    let mut ortho: f64 = 0.0;
    for j in 0..k {
        for i in 0..k {
            let target = if i == j { 1.0 } else { 0.0 };
            ortho = ortho.max((gm[j * k + i] - target).abs());
        }
    }
    Ok((lam, phi, residuals, ortho))
}
