//! How much an edit changes a sequence's edge lengths: the measure the
//! weighting comparison (paper Fig. 4) reports.

use meshseq::MeshSequence;
use meshseq::geometry::{Vec3, norm, sub};
use meshseq::{Error, ErrorKind, Result};

/// Mean relative edge-length distortion of `edited` against the rest
/// sequence `seq`, over the frames `frames`:
///
/// ```text
/// D = 1 / (|frames| E) * sum over k in frames, edges {i, j} of |l'[k][ij] - l[k][ij]| / l[k][ij]
/// ```
///
/// with `l[k][ij] = |p[k][i] - p[k][j]|` the rest length (positive: the
/// sequence has no zero-length edge) and `l'` the same length in `edited`.
/// It is dimensionless (0: every edge kept its length; 0.1: edges changed
/// length by 10% on average) and invariant under rigid motions of each edited
/// frame, so a key frame edited by a rigid motion contributes 0.
///
/// Shapes: `edited` is `K x V` points, frame-major, like `seq.positions()`;
/// each entry of `frames` is `< K` (repeats count twice).
///
/// Errors: `edited` of the wrong length ([`ErrorKind::DimensionMismatch`]),
/// no frame or a frame out of range ([`ErrorKind::InvalidArgument`]).
pub fn mean_relative_edge_distortion(
    seq: &MeshSequence,
    edited: &[Vec3],
    frames: &[usize],
) -> Result<f64> {
    let (v, n_frames) = (seq.n_vertices(), seq.n_frames());
    if edited.len() != v * n_frames {
        return Err(Error::new(
            ErrorKind::DimensionMismatch,
            format!(
                "edited sequence has {} points, K x V = {}",
                edited.len(),
                v * n_frames
            ),
        ));
    }
    if frames.is_empty() {
        return Err(Error::invalid_argument(
            "edge-length distortion over no frame",
        ));
    }
    if let Some(&k) = frames.iter().find(|&&k| k >= n_frames) {
        return Err(Error::invalid_argument(format!(
            "frame {k} is out of range (K = {n_frames})"
        )));
    }
    let edges = seq.connectivity().edges();
    let mut total = 0.0;
    for &k in frames {
        let (rest, moved) = (seq.frame(k), &edited[k * v..(k + 1) * v]);
        for &[i, j] in edges {
            let (i, j) = (i as usize, j as usize);
            let l = norm(sub(rest[i], rest[j]));
            let l_edited = norm(sub(moved[i], moved[j]));
            total += (l_edited - l).abs() / l;
        }
    }
    Ok(total / (frames.len() * edges.len()) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;
    use meshseq::BarShape;

    #[test]
    fn rigid_motion_is_free_and_stretching_is_measured() {
        let bar = BarShape {
            n_around: 6,
            n_along: 4,
            ..BarShape::default()
        };
        let seq = bar.bending_sequence(3, 0.5).unwrap();
        let v = seq.n_vertices();
        let mut edited = seq.positions().to_vec();
        // Frame 0: a rotation by 90 degrees about z and a shift; frame 2: scaled by 1.1.
        for p in &mut edited[..v] {
            *p = [-p[1] + 3.0, p[0], p[2] - 1.0];
        }
        for p in &mut edited[2 * v..] {
            *p = p.map(|c| 1.1 * c);
        }
        let d = |frames: &[usize]| mean_relative_edge_distortion(&seq, &edited, frames).unwrap();
        assert!(d(&[0]) < 1e-14);
        assert_eq!(d(&[1]), 0.0);
        assert!((d(&[2]) - 0.1).abs() < 1e-12);
        assert!((d(&[0, 1, 2]) - 0.1 / 3.0).abs() < 1e-12);
        assert!(mean_relative_edge_distortion(&seq, &edited, &[3]).is_err());
        assert!(mean_relative_edge_distortion(&seq, &edited, &[]).is_err());
        assert!(mean_relative_edge_distortion(&seq, &edited[1..], &[0]).is_err());
    }
}
