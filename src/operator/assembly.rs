//! The assembly of the operator's values on its pattern (SPEC §4): the
//! weights and mass (from the dual measures or a uniform scheme), `W` with
//! its diagonal, and the scaled `L` and `Delta_u`.

use rayon::prelude::*;

use super::pattern::{DIAGONAL, RowTemplate, for_each_frame_mut, frame_blocks};
use crate::duals::DualMeasures;
use crate::error::{Error, Result, try_vec};
use crate::sequence::MeshSequence;
use crate::sparse::SparsityPattern;
use crate::weighting::{TemporalBand, UniformWeights};

/// Where the weights and the mass come from.
#[derive(Debug, Clone)]
pub(super) enum Weights {
    /// The dual-cell measures (SPEC §3).
    Dec(DualMeasures),
    /// A geometry-free scheme.
    Uniform(UniformWeights),
}

impl Weights {
    pub(super) fn mass(&self) -> &[f64] {
        match self {
            Weights::Dec(m) => m.mass(),
            Weights::Uniform(u) => u.mass(),
        }
    }

    pub(super) fn spatial_weights(&self) -> &[f64] {
        match self {
            Weights::Dec(m) => m.spatial_weights(),
            Weights::Uniform(u) => u.spatial_weights(),
        }
    }

    pub(super) fn temporal_weights(&self) -> &[f64] {
        match self {
            Weights::Dec(m) => m.temporal_weights(),
            Weights::Uniform(u) => u.temporal_weights(),
        }
    }
}

/// Values of `W` on the pattern: off-diagonal entries are the weights, each
/// diagonal entry minus the sum of its row's off-diagonal entries in storage order.
pub(super) fn stiffness_values(
    seq: &MeshSequence,
    template: &RowTemplate,
    band: &TemporalBand,
    pattern: &SparsityPattern,
    weights: &Weights,
) -> Result<Vec<f64>> {
    let v = seq.n_vertices();
    let n_edges = seq.connectivity().n_edges();
    let (w, wt) = (weights.spatial_weights(), weights.temporal_weights());
    let offsets: Vec<usize> = (1..=band.radius())
        .map(|d| band.offset_range(d).start)
        .collect();
    // Weight of the edge from (k, i) to (k+d, i).
    let temporal = |d: usize, k: usize, i: usize| wt[offsets[d - 1] + k * v + i];
    let mut values = try_vec(pattern.nnz(), 0.0)?;
    for_each_frame_mut(&mut values, pattern.indptr(), v, |k, out| {
        let wk = &w[k * n_edges..(k + 1) * n_edges];
        let (before, after) = (band.n_before(k), band.n_after(k));
        let mut p = 0;
        for i in 0..v {
            let start = p;
            let mut diagonal_at = 0;
            for d in (1..=before).rev() {
                out[p] = temporal(d, k - d, i);
                p += 1;
            }
            for &e in &template.edges[template.row(i)] {
                if e == DIAGONAL {
                    diagonal_at = p;
                } else {
                    out[p] = wk[e as usize];
                }
                p += 1;
            }
            for d in 1..=after {
                out[p] = temporal(d, k, i);
                p += 1;
            }
            // The diagonal slot is still 0 here, so it does not enter the sum.
            let off_sum: f64 = out[start..p].iter().sum();
            out[diagonal_at] = -off_sum;
        }
    });
    Ok(values)
}

/// `L = W[r][c] * (s[r] * s[c])` and `Delta_u = W[r][c] * inv_mass[r]` on the
/// pattern, in one pass frame by frame (`s = 1/sqrt(m)`; `s[r] * s[c]` is
/// commutative, so `L` stays exactly symmetric).
pub(super) fn scaled(
    pattern: &SparsityPattern,
    stiffness: &[f64],
    n_vertices: usize,
    inv_root: &[f64],
    inv_mass: &[f64],
) -> Result<(Vec<f64>, Vec<f64>)> {
    let (indptr, indices) = (pattern.indptr(), pattern.indices());
    let (mut symmetric, mut unsymmetric) = (
        try_vec(stiffness.len(), 0.0)?,
        try_vec(stiffness.len(), 0.0)?,
    );
    let blocks = frame_blocks(&mut symmetric, indptr, n_vertices)
        .into_par_iter()
        .zip(frame_blocks(&mut unsymmetric, indptr, n_vertices));
    blocks.enumerate().for_each(|(k, (l, u))| {
        let rows = k * n_vertices..(k + 1) * n_vertices;
        let base = indptr[rows.start];
        for r in rows {
            for p in indptr[r]..indptr[r + 1] {
                let w = stiffness[p];
                l[p - base] = w * (inv_root[r] * inv_root[indices[p] as usize]);
                u[p - base] = w * inv_mass[r];
            }
        }
    });
    Ok((symmetric, unsymmetric))
}

/// Refuses non-finite values: with valid input they arise only when `beta`
/// is so extreme that `sqrt(beta)` or its inverse leaves the range of `f64`
/// (e.g. a subnormal beta makes `L` overflow). Frames are named from
/// `first_frame`.
pub(super) fn check_finite(
    name: &str,
    values: &[f64],
    pattern: &SparsityPattern,
    n_vertices: usize,
    first_frame: usize,
    beta: f64,
) -> Result<()> {
    // A plain scan per chunk: rayon's `position_first` costs ~10x more per
    // element, and this check runs on every array of the operator.
    const CHUNK: usize = 1 << 14;
    let first_bad = |(c, chunk): (usize, &[f64])| {
        let i = chunk.iter().position(|x| !x.is_finite())?;
        Some(c * CHUNK + i)
    };
    let Some(p) = values
        .par_chunks(CHUNK)
        .enumerate()
        .find_map_first(first_bad)
    else {
        return Ok(());
    };
    // `values` is either per unknown (the mass) or per stored entry.
    let row = if values.len() == pattern.n() {
        p
    } else {
        pattern.indptr().partition_point(|&start| start <= p) - 1
    };
    Err(Error::invalid_argument(format!(
        "beta = {beta:e} is outside the range the operator can represent: {name} is not finite \
         at frame {} vertex {}",
        first_frame + row / n_vertices,
        row % n_vertices
    )))
}
