//! The assembly of the measures: every interval's integrals summed per
//! vertex and per edge (intervals in parallel, each in triangle order), then
//! each frame's measures from the half intervals before and after it.

use rayon::prelude::*;

use super::options::{DualOptions, SpatialDual};
use super::prism::{NOT_ADAPTIVE, prism};
use crate::error::{Error, ErrorKind, Result, try_vec};
use crate::geometry::{norm, sub};
use crate::sequence::MeshSequence;

/// What the adaptive rule did (all zero for fixed-node quadrature).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct QuadratureStats {
    /// Number of (triangle, half interval) integrations.
    pub integrations: usize,
    /// How many of them bisected at least once.
    pub bisected: usize,
    /// Deepest bisection level reached (0: none).
    pub max_depth: u32,
}

/// The integrals of one interval `k..k+1`, summed per vertex and edge (SPEC
/// §3.1-3.3), triangles in increasing order; index 0 of each pair is the half
/// interval next to frame `k`, index 1 the one next to frame `k+1`.
pub(super) struct IntervalSums {
    /// `sum_f H[k][f] int A_f`, per vertex (`V` each; the 1/3 comes later).
    area: [Vec<f64>; 2],
    /// `sum_f H[k][f] int (spatial integrand)`, per edge (`E` each).
    spatial: [Vec<f64>; 2],
    /// `sum_f A_f(1/2)`, per vertex (`V`).
    mid_area: Vec<f64>,
    stats: QuadratureStats,
}

/// The sums of every interval, intervals in parallel (each one sequential
/// over its triangles, so the sums do not depend on the thread count); the
/// first error in (interval, triangle) order is returned. Only these per-frame
/// sums are kept, not the `(K-1) x F` prism integrals.
///
/// With `progress`, the intervals run in chunks of as many intervals as the
/// pool has threads, and `progress(done, K-1)` is called on the calling
/// thread after each chunk (`done` intervals finished); `false` stops with
/// [`ErrorKind::Cancelled`]. Every interval is computed alone, so the chunks
/// change no bit of the sums.
pub(super) fn interval_sums(
    seq: &MeshSequence,
    opts: &DualOptions,
    big_h: &[f64],
    mut progress: Option<&mut dyn FnMut(usize, usize) -> bool>,
) -> Result<Vec<IntervalSums>> {
    let n_tris = seq.n_triangles();
    let n_intervals = seq.n_frames() - 1;
    let chunk = match progress {
        Some(_) => rayon::current_num_threads().max(1),
        None => n_intervals.max(1),
    };
    let mut out = Vec::new();
    out.try_reserve_exact(n_intervals)?;
    let mut begin = 0;
    while begin < n_intervals {
        let end = (begin + chunk).min(n_intervals);
        let sums: Vec<Result<IntervalSums>> = (begin..end)
            .into_par_iter()
            .map(|k| one_interval(seq, opts, &big_h[k * n_tris..(k + 1) * n_tris], k))
            .collect();
        for s in sums {
            out.push(s?);
        }
        begin = end;
        if let Some(cb) = progress.as_deref_mut()
            && !cb(end, n_intervals)
        {
            return Err(Error::new(
                ErrorKind::Cancelled,
                format!(
                    "operator assembly cancelled by the progress callback in the measures \
                     stage, after {end} of {n_intervals} frame intervals"
                ),
            ));
        }
    }
    Ok(out)
}

fn one_interval(
    seq: &MeshSequence,
    opts: &DualOptions,
    big_h: &[f64],
    k: usize,
) -> Result<IntervalSums> {
    let conn = seq.connectivity();
    let (v, e) = (seq.n_vertices(), conn.n_edges());
    let mut out = IntervalSums {
        area: [try_vec(v, 0.0)?, try_vec(v, 0.0)?],
        spatial: [try_vec(e, 0.0)?, try_vec(e, 0.0)?],
        mid_area: try_vec(v, 0.0)?,
        stats: QuadratureStats::default(),
    };
    for (f, (tri, edges)) in conn
        .triangles()
        .iter()
        .zip(conn.triangle_edges())
        .enumerate()
    {
        let p = prism(seq, opts, k, f)?;
        let h = big_h[f];
        for (half, hi) in p.halves.iter().enumerate() {
            if hi.depth != NOT_ADAPTIVE {
                out.stats.integrations += 1;
                out.stats.bisected += usize::from(hi.depth > 0);
                out.stats.max_depth = out.stats.max_depth.max(u32::from(hi.depth));
            }
            for &i in tri {
                out.area[half][i as usize] += h * hi.area;
            }
            for (c, &edge) in edges.iter().enumerate() {
                out.spatial[half][edge as usize] += h * hi.spatial[c];
            }
        }
        for &i in tri {
            out.mid_area[i as usize] += p.mid_area;
        }
    }
    Ok(out)
}

pub(super) fn total_stats(sums: &[IntervalSums]) -> QuadratureStats {
    sums.iter()
        .fold(QuadratureStats::default(), |a, s| QuadratureStats {
            integrations: a.integrations + s.stats.integrations,
            bisected: a.bisected + s.stats.bisected,
            max_depth: a.max_depth.max(s.stats.max_depth),
        })
}

/// `out[k] = (after[k] + before[k]) / divisor`, frames in parallel: for frame `k`
/// the half after it (interval `k`) and the half before it (interval `k-1`),
/// `pick` choosing the per-vertex or per-edge sums of a half.
fn per_frame(
    sums: &[IntervalSums],
    len: usize,
    divisor: f64,
    pick: impl Fn(&IntervalSums, usize) -> &[f64] + Sync,
) -> Result<Vec<f64>> {
    let nf = sums.len() + 1;
    let mut out = try_vec(nf * len, 0.0)?;
    out.par_chunks_mut(len).enumerate().for_each(|(k, ok)| {
        let after = (k + 1 < nf).then(|| pick(&sums[k], 0));
        let before = (k > 0).then(|| pick(&sums[k - 1], 1));
        for (i, o) in ok.iter_mut().enumerate() {
            let a = after.map_or(0.0, |x| x[i]);
            let b = before.map_or(0.0, |x| x[i]);
            *o = (a + b) / divisor;
        }
    });
    Ok(out)
}

/// `m[k][i]`, `K x V` (SPEC §3.1).
pub(super) fn mass(seq: &MeshSequence, sums: &[IntervalSums]) -> Result<Vec<f64>> {
    per_frame(sums, seq.n_vertices(), 3.0, |s, half| &s.area[half])
}

/// `w[k][e]`, `K x E` (SPEC §3.2): for the barycentric dual divided by the
/// frame's edge length.
pub(super) fn spatial_weights(
    seq: &MeshSequence,
    dual: SpatialDual,
    sums: &[IntervalSums],
) -> Result<Vec<f64>> {
    let edges = seq.connectivity().edges();
    let mut w = per_frame(sums, edges.len(), 1.0, |s, half| &s.spatial[half])?;
    if dual == SpatialDual::Barycentric {
        w.par_chunks_mut(edges.len())
            .enumerate()
            .for_each(|(k, wk)| {
                let p = seq.frame(k);
                for (we, &[i, j]) in wk.iter_mut().zip(edges) {
                    let l = norm(sub(p[i as usize], p[j as usize]));
                    *we = if l > 0.0 { *we / l } else { 0.0 };
                }
            });
    }
    Ok(w)
}

/// `dualT[k][i] = (1/3) sum_f A_f(1/2)`, `(K-1) x V` (SPEC §3.3).
pub(super) fn temporal_duals(seq: &MeshSequence, sums: &[IntervalSums]) -> Result<Vec<f64>> {
    let v = seq.n_vertices();
    let mut d = try_vec(sums.len() * v, 0.0)?;
    d.par_chunks_mut(v).zip(sums).for_each(|(dk, s)| {
        dk.iter_mut()
            .zip(&s.mid_area)
            .for_each(|(x, &a)| *x = a / 3.0)
    });
    Ok(d)
}
