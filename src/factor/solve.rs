//! Triangular solves with a supernodal factor, on right-hand sides stored
//! row-major (`n x k`, the `k` values of one unknown adjacent).
//!
//! faer's own supernodal solve keeps the right-hand sides column-major and
//! scatters each supernode's update one column at a time; with ARAP's 4
//! columns the row-major layout touches each updated row once (one cache
//! line instead of four), and the dense kernels work on contiguous blocks.

use faer::linalg::matmul::matmul;
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::sparse::linalg::cholesky::supernodal::{SupernodalLltRef, SymbolicSupernodalCholesky};
use faer::{Accum, MatMut, MatRef, Par};

/// Solves `L L^T X = B` in place; `x` is row-major `n x k`.
pub(crate) fn supernodal_solve(
    symbolic: &SymbolicSupernodalCholesky<usize>,
    l_values: &[f64],
    x: &mut [f64],
    k: usize,
    par: Par,
) {
    let factor = SupernodalLltRef::new(symbolic, l_values);
    let mut tmp = Vec::new();
    for s in 0..symbolic.n_supernodes() {
        let node = factor.supernode(s);
        forward(
            node.start(),
            node.pattern(),
            node.val(),
            x,
            k,
            &mut tmp,
            par,
        );
    }
    for s in (0..symbolic.n_supernodes()).rev() {
        let node = factor.supernode(s);
        backward(
            node.start(),
            node.pattern(),
            node.val(),
            x,
            k,
            &mut tmp,
            par,
        );
    }
}

/// `x_top <- L_top^-1 x_top`, then `x[pattern] -= L_bot x_top`.
fn forward(
    start: usize,
    pattern: &[usize],
    val: MatRef<'_, f64>,
    x: &mut [f64],
    k: usize,
    tmp: &mut Vec<f64>,
    par: Par,
) {
    let w = val.ncols();
    let (top, bot) = val.split_at_row(w);
    // The pattern lies after the supernode's own rows.
    let (head, tail) = x.split_at_mut((start + w) * k);
    let x_top = &mut head[start * k..];
    if w == 1 {
        // Thin supernodes are common at the leaves: no dense-kernel overhead.
        let inv = 1.0 / top[(0, 0)];
        x_top.iter_mut().for_each(|v| *v *= inv);
        for (r, &i) in pattern.iter().enumerate() {
            let lij = bot[(r, 0)];
            let row = &mut tail[(i - start - 1) * k..][..k];
            row.iter_mut()
                .zip(x_top.iter())
                .for_each(|(v, &t)| *v -= lij * t);
        }
        return;
    }
    solve_lower_triangular_in_place(top, MatMut::from_row_major_slice_mut(x_top, w, k), par);
    if pattern.is_empty() {
        return;
    }
    tmp.clear();
    tmp.resize(pattern.len() * k, 0.0);
    matmul(
        MatMut::from_row_major_slice_mut(tmp, pattern.len(), k),
        Accum::Replace,
        bot,
        MatRef::from_row_major_slice(x_top, w, k),
        1.0,
        par,
    );
    for (r, &i) in pattern.iter().enumerate() {
        let row = &mut tail[(i - start - w) * k..][..k];
        row.iter_mut()
            .zip(&tmp[r * k..][..k])
            .for_each(|(v, &t)| *v -= t);
    }
}

/// `x_top -= L_bot^T x[pattern]`, then `x_top <- L_top^-T x_top`.
fn backward(
    start: usize,
    pattern: &[usize],
    val: MatRef<'_, f64>,
    x: &mut [f64],
    k: usize,
    tmp: &mut Vec<f64>,
    par: Par,
) {
    let w = val.ncols();
    let (top, bot) = val.split_at_row(w);
    let (head, tail) = x.split_at_mut((start + w) * k);
    let x_top = &mut head[start * k..];
    if w == 1 {
        for (r, &i) in pattern.iter().enumerate() {
            let lij = bot[(r, 0)];
            let row = &tail[(i - start - 1) * k..][..k];
            x_top.iter_mut().zip(row).for_each(|(v, &t)| *v -= lij * t);
        }
        let inv = 1.0 / top[(0, 0)];
        x_top.iter_mut().for_each(|v| *v *= inv);
        return;
    }
    if !pattern.is_empty() {
        tmp.clear();
        tmp.reserve(pattern.len() * k);
        for &i in pattern {
            tmp.extend_from_slice(&tail[(i - start - w) * k..][..k]);
        }
        matmul(
            MatMut::from_row_major_slice_mut(x_top, w, k),
            Accum::Add,
            bot.transpose(),
            MatRef::from_row_major_slice(tmp, pattern.len(), k),
            -1.0,
            par,
        );
    }
    solve_upper_triangular_in_place(
        top.transpose(),
        MatMut::from_row_major_slice_mut(x_top, w, k),
        par,
    );
}
