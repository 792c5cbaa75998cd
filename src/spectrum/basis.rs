//! Dense kernels on tall blocks of vectors in the mass inner product
//! `<x, y>_M = x^T M y` (`M` diagonal): Gram matrices, block products and
//! rank-revealing M-orthonormalisation.
//!
//! Blocks are column-major `n x c` slices. Every product runs over fixed row
//! chunks ([`CHUNK`] rows, independent of the thread count) with faer's
//! sequential dense kernels, and the partial sums of a reduction are added in
//! chunk order, so results do not depend on the number of threads.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use rayon::prelude::*;

/// Rows per chunk of the parallel reductions.
const CHUNK: usize = 2048;

/// `G = A^T M B` (`a`: `n x ca`, `b`: `n x cb`), returned column-major `ca x cb`.
pub(crate) fn gram(mass: &[f64], a: &[f64], ca: usize, b: &[f64], cb: usize) -> Vec<f64> {
    let n = mass.len();
    if n == 0 || ca == 0 || cb == 0 {
        return vec![0.0; ca * cb];
    }
    let partials: Vec<Vec<f64>> = (0..n.div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let r0 = c * CHUNK;
            let len = CHUNK.min(n - r0);
            let mut mb = vec![0.0; len * cb];
            for j in 0..cb {
                let bj = &b[j * n + r0..j * n + r0 + len];
                for ((t, &m), &x) in mb[j * len..(j + 1) * len]
                    .iter_mut()
                    .zip(&mass[r0..r0 + len])
                    .zip(bj)
                {
                    *t = m * x;
                }
            }
            let mut g = vec![0.0; ca * cb];
            let a_c = MatRef::from_column_major_slice_with_stride(&a[r0..], len, ca, n);
            matmul(
                MatMut::from_column_major_slice_mut(&mut g, ca, cb),
                Accum::Replace,
                a_c.transpose(),
                MatRef::from_column_major_slice(&mb, len, cb),
                1.0,
                Par::Seq,
            );
            g
        })
        .collect();
    let mut g = vec![0.0; ca * cb];
    for p in &partials {
        for (x, y) in g.iter_mut().zip(p) {
            *x += y;
        }
    }
    g
}

/// `Y = A S` (`a`: `n x ca`, `s`: column-major `ca x cs`), `n x cs`.
pub(crate) fn times(n: usize, a: &[f64], ca: usize, s: &[f64], cs: usize) -> Vec<f64> {
    let mut y = vec![0.0; n * cs];
    times_add(n, a, ca, s, cs, 1.0, &mut y);
    y
}

/// `Y += scale * A S` (shapes as in [`times`]).
pub(crate) fn times_add(
    n: usize,
    a: &[f64],
    ca: usize,
    s: &[f64],
    cs: usize,
    scale: f64,
    y: &mut [f64],
) {
    if n == 0 || cs == 0 || ca == 0 {
        return;
    }
    let s_mat = MatRef::from_column_major_slice(s, ca, cs);
    let mut parts = Vec::with_capacity(n.div_ceil(CHUNK));
    let mut rest = MatMut::from_column_major_slice_mut(y, n, cs);
    while rest.nrows() > CHUNK {
        let (top, bottom) = rest.split_at_row_mut(CHUNK);
        parts.push(top);
        rest = bottom;
    }
    parts.push(rest);
    parts.into_par_iter().enumerate().for_each(|(c, part)| {
        let r0 = c * CHUNK;
        let a_c = MatRef::from_column_major_slice_with_stride(&a[r0..], part.nrows(), ca, n);
        matmul(part, Accum::Add, a_c, s_mat, scale, Par::Seq);
    });
}

/// The M-norm of each column of `x` (`n x c`).
pub(crate) fn m_norms(mass: &[f64], x: &[f64], c: usize) -> Vec<f64> {
    let n = mass.len();
    (0..c)
        .map(|j| {
            let col = &x[j * n..(j + 1) * n];
            gram(mass, col, 1, col, 1)[0].max(0.0).sqrt()
        })
        .collect()
}

/// M-orthogonalises the block `p` (`n x c`) against the M-orthonormal
/// blocks `qs` (each `(q, columns)`, `q` column-major `n x columns`, all
/// mutually M-orthogonal) and orthonormalises it within itself: two passes
/// of block Gram–Schmidt against every `q`, then two passes of Gram–Schmidt
/// against the columns already accepted, column by column (and once more
/// against everything when a column loses more than half its norm there).
///
/// Returns `R` (column-major `c x c`, upper triangular) with
/// `p_in - sum_q Q Q^T M p_in = P_out R`. A column whose norm falls below
/// `drop * (its norm on entry)` is numerically in the span of the others:
/// its diagonal entry of `R` is zero (its coefficients on the accepted
/// columns stay) and it is replaced by `fresh(j)` made orthonormal in the
/// same way (so the block keeps `c` columns); when a fresh column too is
/// dependent, a further one is drawn.
pub(crate) fn orthonormalise(
    mass: &[f64],
    qs: &[(&[f64], usize)],
    p: &mut [f64],
    c: usize,
    drop: f64,
    fresh: &mut dyn FnMut(usize) -> Vec<f64>,
) -> Vec<f64> {
    let n = mass.len();
    let mut r = vec![0.0; c * c];
    let entry = m_norms(mass, p, c);
    // Block passes against the kept blocks.
    for _ in 0..2 {
        for &(q, cq) in qs {
            project_out(mass, q, cq, p, c);
        }
    }
    let mut draws = 0usize;
    for j in 0..c {
        let mut is_fresh = false;
        let mut reference = entry[j];
        loop {
            let before = m_norms(mass, &p[j * n..(j + 1) * n], 1)[0];
            for _ in 0..2 {
                let (done, rest) = p.split_at_mut(j * n);
                let col = &mut rest[..n];
                let h = gram(mass, done, j, col, 1);
                times_add(n, done, j, &h, 1, -1.0, col);
                if !is_fresh {
                    for (i, &hi) in h.iter().enumerate() {
                        r[j * c + i] += hi;
                    }
                }
            }
            let mut norm = m_norms(mass, &p[j * n..(j + 1) * n], 1)[0];
            if norm > drop * reference && norm < 0.5 * before {
                // Cancellation inside the block magnifies what the block
                // passes left of the kept blocks: once more against all.
                let (done, rest) = p.split_at_mut(j * n);
                let col = &mut rest[..n];
                for &(q, cq) in qs {
                    project_out(mass, q, cq, col, 1);
                }
                let h = gram(mass, done, j, col, 1);
                times_add(n, done, j, &h, 1, -1.0, col);
                if !is_fresh {
                    for (i, &hi) in h.iter().enumerate() {
                        r[j * c + i] += hi;
                    }
                }
                norm = m_norms(mass, col, 1)[0];
            }
            let col = &mut p[j * n..(j + 1) * n];
            if norm > drop * reference && norm > 0.0 {
                col.iter_mut().for_each(|x| *x /= norm);
                if !is_fresh {
                    r[j * c + j] = norm;
                }
                break;
            }
            // Dependent: what remains is dropped, a fresh direction takes its place.
            is_fresh = true;
            draws += 1;
            col.copy_from_slice(&fresh(draws));
            reference = m_norms(mass, col, 1)[0];
            for _ in 0..2 {
                for &(q, cq) in qs {
                    project_out(mass, q, cq, col, 1);
                }
            }
        }
    }
    r
}

/// `p -= Q (Q^T M p)` (`q`: `n x cq` M-orthonormal, `p`: `n x c`).
pub(crate) fn project_out(mass: &[f64], q: &[f64], cq: usize, p: &mut [f64], c: usize) {
    if cq == 0 || c == 0 {
        return;
    }
    let n = mass.len();
    let h = gram(mass, q, cq, p, c);
    times_add(n, q, cq, &h, c, -1.0, p);
}
