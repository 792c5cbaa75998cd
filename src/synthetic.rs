//! Procedural mesh sequences for demos, tests and benchmarks: a closed tube
//! (a "bar") that bends over time, as in the paper's Figs. 3–4.

use crate::error::Result;
use crate::geometry::Vec3;
use crate::sequence::{MeshSequence, SequenceOptions};

/// Shape of a procedural bar: a closed tube of radius `radius` and length
/// `length` along +y, `n_around` vertices per ring, `n_along` rings, capped
/// at both ends by one centre vertex each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarShape {
    /// Vertices per ring (>= 3).
    pub n_around: usize,
    /// Rings along the bar (>= 2).
    pub n_along: usize,
    /// Tube radius.
    pub radius: f64,
    /// Tube length.
    pub length: f64,
}

impl Default for BarShape {
    fn default() -> Self {
        BarShape {
            n_around: 16,
            n_along: 24,
            radius: 0.1,
            length: 1.0,
        }
    }
}

impl BarShape {
    /// Number of vertices: `n_around * n_along + 2`.
    pub fn n_vertices(&self) -> usize {
        self.n_around * self.n_along + 2
    }

    /// The triangles of the closed tube (consistently oriented, outward).
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        let (na, nl) = (self.n_around, self.n_along);
        let id = |ring: usize, j: usize| (ring * na + j % na) as u32;
        let mut tris = Vec::with_capacity(2 * na * nl);
        for r in 0..nl - 1 {
            for j in 0..na {
                let (a, b, c, d) = (id(r, j), id(r, j + 1), id(r + 1, j), id(r + 1, j + 1));
                tris.push([a, c, b]);
                tris.push([b, c, d]);
            }
        }
        let (bottom, top) = ((na * nl) as u32, (na * nl + 1) as u32);
        for j in 0..na {
            tris.push([bottom, id(0, j), id(0, j + 1)]);
            tris.push([top, id(nl - 1, j + 1), id(nl - 1, j)]);
        }
        tris
    }

    /// Rest positions: rings at heights `0..length`, caps at the ends.
    pub fn rest_positions(&self) -> Vec<Vec3> {
        let (na, nl) = (self.n_around, self.n_along);
        let mut p = Vec::with_capacity(self.n_vertices());
        for r in 0..nl {
            let y = self.length * r as f64 / (nl - 1) as f64;
            for j in 0..na {
                let a = std::f64::consts::TAU * j as f64 / na as f64;
                p.push([self.radius * a.cos(), y, self.radius * a.sin()]);
            }
        }
        p.push([0.0, 0.0, 0.0]);
        p.push([0.0, self.length, 0.0]);
        p
    }

    /// The rest positions bent in the x-y plane so that the bar's axis is a
    /// circular arc of total angle `angle` (radians), its bottom end fixed.
    pub fn bent_positions(&self, angle: f64) -> Vec<Vec3> {
        self.rest_positions()
            .into_iter()
            .map(|p| bend(p, angle, self.length))
            .collect()
    }

    /// A `n_frames`-frame sequence bending from straight to `max_angle`
    /// (linearly in time), times `0, 1, ..., K-1`.
    pub fn bending_sequence(&self, n_frames: usize, max_angle: f64) -> Result<MeshSequence> {
        let denom = (n_frames.max(2) - 1) as f64;
        let positions = (0..n_frames)
            .flat_map(|k| self.bent_positions(max_angle * k as f64 / denom))
            .collect();
        self.sequence(positions)
    }

    /// `n_frames` identical copies of the rest bar (paper Fig. 3 input).
    pub fn static_sequence(&self, n_frames: usize) -> Result<MeshSequence> {
        let rest = self.rest_positions();
        let positions = (0..n_frames).flat_map(|_| rest.iter().copied()).collect();
        self.sequence(positions)
    }

    /// The bar's sequence with the given frame-major positions, times 0, 1, ...
    fn sequence(&self, positions: Vec<Vec3>) -> Result<MeshSequence> {
        MeshSequence::new(
            self.n_vertices(),
            self.triangles(),
            positions,
            None,
            SequenceOptions::default(),
        )
    }
}

/// Bends point `p` of a bar of length `len` along +y so that its axis follows
/// an arc of total angle `angle` in the x-y plane (arc length preserved).
fn bend(p: Vec3, angle: f64, len: f64) -> Vec3 {
    if angle.abs() < 1e-12 {
        return p;
    }
    let radius = len / angle;
    let theta = p[1] / radius;
    let r = radius - p[0];
    [radius - r * theta.cos(), r * theta.sin(), p[2]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bar_is_a_valid_closed_sequence() {
        let bar = BarShape::default();
        let seq = bar.bending_sequence(5, 1.0).unwrap();
        assert_eq!(seq.n_vertices(), bar.n_vertices());
        assert_eq!(seq.connectivity().n_boundary_edges(), 0);
        // Bending preserves the axis length: the top cap centre stays at arc length `length`.
        let top = seq.frame(4)[bar.n_vertices() - 1];
        let chord = crate::geometry::norm(top);
        let expected = 2.0 * (bar.length / 1.0) * (0.5f64).sin();
        assert!((chord - expected).abs() < 1e-12, "{chord} vs {expected}");
    }
}
