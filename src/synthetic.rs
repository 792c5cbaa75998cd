//! Procedural mesh sequences for demos, tests and benchmarks: a closed tube
//! (a "bar") that bends over time, as in the paper's Figs. 3–4, evenly or
//! deliberately unevenly tessellated.

use crate::error::{Error, Result};
use crate::geometry::Vec3;
use crate::sequence::{MeshSequence, SequenceOptions};

/// How a bar's rings, and the vertices of each ring, are spaced.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum BarTessellation {
    /// Equal gaps between rings and around each ring (default).
    #[default]
    Uniform,
    /// Gaps that vary smoothly and strongly: between rings the gap follows
    /// `1 + c cos(3 pi s)` (`s` in `[0, 1]` from bottom to top: widest at the
    /// bottom and at two thirds of the length, narrowest at one third and at
    /// the top), around a ring `1 + c' cos(a)` (`a` the angle from +x: widest
    /// on the +x side, narrowest on the -x side). `c` and `c'` are chosen so
    /// that the largest gap is about `along` (resp. `around`) times the
    /// smallest. Cells therefore range from long and thin along the bar to
    /// long and thin around it, and differ in area by about `along x around`.
    Graded {
        /// Largest / smallest gap between rings, finite and `>= 1`.
        along: f64,
        /// Largest / smallest gap around a ring, finite and `>= 1`.
        around: f64,
    },
}

impl BarTessellation {
    /// The amplitudes `(c, c')` of the spacing (0 for uniform), or an error
    /// naming a ratio that is not finite and `>= 1`.
    fn amplitudes(&self) -> Result<(f64, f64)> {
        match *self {
            BarTessellation::Uniform => Ok((0.0, 0.0)),
            BarTessellation::Graded { along, around } => {
                let amplitude = |name: &str, ratio: f64| {
                    if ratio.is_finite() && ratio >= 1.0 {
                        Ok((ratio - 1.0) / (ratio + 1.0))
                    } else {
                        Err(Error::invalid_argument(format!(
                            "bar tessellation: the {name} gap ratio must be finite and >= 1, got {ratio}"
                        )))
                    }
                };
                Ok((amplitude("along", along)?, amplitude("around", around)?))
            }
        }
    }
}

/// `s + c sin(2 pi m s) / (2 pi m)`: a monotone map of `[0, 1]` onto itself
/// (for `c < 1` and `2m` integer) whose derivative is `1 + c cos(2 pi m s)`.
fn warp(s: f64, c: f64, m: f64) -> f64 {
    let w = std::f64::consts::TAU * m;
    s + c * (w * s).sin() / w
}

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
    /// Spacing of rings and ring vertices (default uniform).
    pub tessellation: BarTessellation,
}

impl Default for BarShape {
    fn default() -> Self {
        BarShape {
            n_around: 16,
            n_along: 24,
            radius: 0.1,
            length: 1.0,
            tessellation: BarTessellation::Uniform,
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

    /// Rest positions: rings at heights `0..length`, caps at the ends,
    /// spaced as [`tessellation`](Self::tessellation) says.
    ///
    /// # Panics
    /// If the tessellation's ratios are not finite and `>= 1` (the sequence
    /// constructors return that as an error instead).
    pub fn rest_positions(&self) -> Vec<Vec3> {
        let (c_along, c_around) = self
            .tessellation
            .amplitudes()
            .unwrap_or_else(|e| panic!("{e}"));
        let (na, nl) = (self.n_around, self.n_along);
        let mut p = Vec::with_capacity(self.n_vertices());
        for r in 0..nl {
            let y = self.length * warp(r as f64 / (nl - 1) as f64, c_along, 1.5);
            for j in 0..na {
                let a = std::f64::consts::TAU * warp(j as f64 / na as f64, c_around, 1.0);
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
    /// (linearly in time), times `0, 1, ..., K-1`. Errors: an invalid
    /// tessellation, and those of [`MeshSequence::new`].
    pub fn bending_sequence(&self, n_frames: usize, max_angle: f64) -> Result<MeshSequence> {
        self.tessellation.amplitudes()?;
        let denom = (n_frames.max(2) - 1) as f64;
        let positions = (0..n_frames)
            .flat_map(|k| self.bent_positions(max_angle * k as f64 / denom))
            .collect();
        self.sequence(positions)
    }

    /// `n_frames` identical copies of the rest bar (paper Fig. 3 input).
    pub fn static_sequence(&self, n_frames: usize) -> Result<MeshSequence> {
        self.tessellation.amplitudes()?;
        let rest = self.rest_positions();
        let positions = (0..n_frames).flat_map(|_| rest.iter().copied()).collect();
        self.sequence(positions)
    }

    /// The bar's sequence with the given frame-major positions, times 0, 1, ...
    fn sequence(&self, positions: Vec<Vec3>) -> Result<MeshSequence> {
        self.tessellation.amplitudes()?;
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

    #[test]
    fn graded_bar_has_the_asked_gap_ratios() {
        let bar = BarShape {
            tessellation: BarTessellation::Graded {
                along: 6.0,
                around: 3.0,
            },
            ..BarShape::default()
        };
        let p = bar.rest_positions();
        let (na, nl) = (bar.n_around, bar.n_along);
        let ratio = |gaps: Vec<f64>| {
            let max = gaps.iter().copied().fold(0.0, f64::max);
            max / gaps.iter().copied().fold(f64::INFINITY, f64::min)
        };
        let along = ratio((1..nl).map(|r| p[r * na][1] - p[(r - 1) * na][1]).collect());
        let around = ratio(
            (0..na)
                .map(|j| crate::geometry::norm(crate::geometry::sub(p[(j + 1) % na], p[j])))
                .collect(),
        );
        // Sampled at the rings, the continuous ratio is approached from below.
        assert!(along > 4.5 && along <= 6.0 + 1e-9, "along {along}");
        assert!(around > 2.5 && around <= 3.0 + 1e-9, "around {around}");
        // The ends stay where they are: rings span exactly 0..length.
        assert!(p[0][1].abs() < 1e-15 && (p[(nl - 1) * na][1] - bar.length).abs() < 1e-15);
        let seq = bar.bending_sequence(4, 1.0).unwrap();
        assert_eq!(seq.connectivity().n_boundary_edges(), 0);
        let bad = BarShape {
            tessellation: BarTessellation::Graded {
                along: 0.5,
                around: 2.0,
            },
            ..bar
        };
        let e = bad.bending_sequence(3, 1.0).unwrap_err();
        assert!(e.message().contains("along gap ratio"), "{}", e.message());
    }
}
