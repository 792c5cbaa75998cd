//! Temporal lengths (SPEC §2) and the prism time measure (SPEC §3, Choice).

use rayon::prelude::*;

use crate::error::{Result, try_vec};
use crate::geometry::{dot, sub};
use crate::sequence::MeshSequence;

/// `h[k][i] = sqrt(beta (t[k+1]-t[k])^2 + |p[k+1][i] - p[k][i]|^2)`, `(K-1) x V`.
pub(super) fn temporal_lengths(seq: &MeshSequence, beta: f64) -> Result<Vec<f64>> {
    let (v, t) = (seq.n_vertices(), seq.times());
    let sqrt_beta = beta.sqrt();
    let mut h = try_vec((seq.n_frames() - 1) * v, 0.0)?;
    h.par_chunks_mut(v).enumerate().for_each(|(k, hk)| {
        let dt = sqrt_beta * (t[k + 1] - t[k]);
        let (p0, p1) = (seq.frame(k), seq.frame(k + 1));
        // One square root where squares can neither overflow nor underflow;
        // `hypot` (several times slower) for extreme beta or coordinates.
        let plain = (1e-150..1e150).contains(&dt);
        for (i, hi) in hk.iter_mut().enumerate() {
            let d = sub(p1[i], p0[i]);
            let squared = dot(d, d);
            *hi = if plain && squared < 1e300 {
                (dt * dt + squared).sqrt()
            } else {
                dt.hypot(squared.sqrt())
            };
        }
    });
    Ok(h)
}

/// `H[k][f] = (h[k][a] + h[k][b] + h[k][c]) / 3`, `(K-1) x F`.
pub(super) fn prism_lengths(seq: &MeshSequence, h: &[f64]) -> Result<Vec<f64>> {
    let (v, tris) = (seq.n_vertices(), seq.connectivity().triangles());
    let mut big_h = try_vec((seq.n_frames() - 1) * tris.len(), 0.0)?;
    big_h
        .par_chunks_mut(tris.len())
        .enumerate()
        .for_each(|(k, hk)| {
            let hv = &h[k * v..(k + 1) * v];
            for (out, t) in hk.iter_mut().zip(tris) {
                *out = (hv[t[0] as usize] + hv[t[1] as usize] + hv[t[2] as usize]) / 3.0;
            }
        });
    Ok(big_h)
}
