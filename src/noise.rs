//! Synthetic capture noise for robustness tests, demos and benchmarks: a
//! deterministic seeded Gaussian generator and noised copies of a sequence
//! (i.i.d. per vertex, frame and coordinate, or along the vertex normals),
//! the noise level given in mean edge lengths
//! ([`MeshSequence::mean_edge_length`]).

use crate::error::{Error, Result};
use crate::geometry::{self, Vec3};
use crate::sequence::{MeshSequence, SequenceOptions};

/// A small deterministic pseudo-random generator (SplitMix64): the same seed
/// gives the same numbers on every platform and thread count.
#[derive(Debug, Clone)]
pub struct NoiseRng {
    state: u64,
}

impl NoiseRng {
    /// A generator from a seed (any value, 0 included).
    pub fn new(seed: u64) -> Self {
        NoiseRng { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)` (53 random bits).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal (Box–Muller; one of the pair is used).
    pub fn gaussian(&mut self) -> f64 {
        // 1 - u is in (0, 1], so the logarithm is finite.
        let r = (-2.0 * (1.0 - self.uniform()).ln()).sqrt();
        r * (std::f64::consts::TAU * self.uniform()).cos()
    }
}

/// How noise displaces the vertices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum NoiseModel {
    /// Independent Gaussian offsets per vertex, frame and coordinate (default).
    #[default]
    Isotropic,
    /// One Gaussian offset per vertex and frame along that frame's
    /// area-weighted unit vertex normal (no offset where the normal vanishes).
    AlongNormals,
}

/// Noise of a given model and level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Where the offsets point.
    pub model: NoiseModel,
    /// Standard deviation of each offset, in mean edge lengths of the clean
    /// sequence (finite, `>= 0`).
    pub level: f64,
    /// Seed of the generator.
    pub seed: u64,
}

/// Area-weighted unit vertex normals of one frame, `V` entries (zero where
/// the weighted sum vanishes).
pub fn vertex_normals(seq: &MeshSequence, k: usize) -> Vec<Vec3> {
    let p = seq.frame(k);
    let mut n = vec![[0.0; 3]; seq.n_vertices()];
    for t in seq.connectivity().triangles() {
        let [a, b, c] = t.map(|v| v as usize);
        let face = geometry::cross(geometry::sub(p[b], p[a]), geometry::sub(p[c], p[a]));
        for v in [a, b, c] {
            n[v] = geometry::add(n[v], face);
        }
    }
    for x in &mut n {
        let len = geometry::norm(*x);
        *x = if len > 0.0 {
            geometry::scale(1.0 / len, *x)
        } else {
            [0.0; 3]
        };
    }
    n
}

impl Noise {
    /// The offsets for `seq`, `K*V` frame-major vectors in the sequence's
    /// length unit (drawn frame by frame, vertex by vertex, in a fixed order).
    ///
    /// Errors: a level that is not finite and `>= 0`.
    pub fn offsets(&self, seq: &MeshSequence) -> Result<Vec<Vec3>> {
        if !(self.level.is_finite() && self.level >= 0.0) {
            return Err(Error::invalid_argument(format!(
                "noise level must be finite and >= 0 mean edge lengths, got {}",
                self.level
            )));
        }
        let sigma = self.level * seq.mean_edge_length();
        let mut rng = NoiseRng::new(self.seed);
        let mut out = Vec::with_capacity(seq.positions().len());
        for k in 0..seq.n_frames() {
            match self.model {
                NoiseModel::Isotropic => {
                    for _ in 0..seq.n_vertices() {
                        out.push([0, 1, 2].map(|_| sigma * rng.gaussian()));
                    }
                }
                NoiseModel::AlongNormals => {
                    for n in vertex_normals(seq, k) {
                        out.push(geometry::scale(sigma * rng.gaussian(), n));
                    }
                }
            }
        }
        Ok(out)
    }

    /// A noised copy of `seq` (same connectivity and times), validated with
    /// `options`.
    ///
    /// Errors: a bad level, or the noised positions failing validation (for
    /// example a zero-area triangle under [`DegeneratePolicy::Fail`]).
    ///
    /// [`DegeneratePolicy::Fail`]: crate::sequence::DegeneratePolicy::Fail
    pub fn apply(&self, seq: &MeshSequence, options: SequenceOptions) -> Result<MeshSequence> {
        let offsets = self.offsets(seq)?;
        let positions = seq
            .positions()
            .iter()
            .zip(&offsets)
            .map(|(&p, &d)| geometry::add(p, d))
            .collect();
        seq.with_positions(positions, options)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_has_unit_moments_and_is_reproducible() {
        let mut rng = NoiseRng::new(7);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| rng.gaussian()).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.01, "{var}");
        let mut again = NoiseRng::new(7);
        assert_eq!(again.gaussian().to_bits(), xs[0].to_bits());
    }

    #[test]
    fn offsets_have_the_requested_level() {
        let seq = crate::synthetic::BarShape::default()
            .bending_sequence(4, 1.0)
            .unwrap();
        let unit = seq.mean_edge_length();
        for model in [NoiseModel::Isotropic, NoiseModel::AlongNormals] {
            let noise = Noise {
                model,
                level: 0.1,
                seed: 3,
            };
            let d = noise.offsets(&seq).unwrap();
            // Per coordinate for i.i.d., along the normal otherwise.
            let per = if model == NoiseModel::Isotropic {
                3.0
            } else {
                1.0
            };
            let rms = (d.iter().map(|x| geometry::dot(*x, *x)).sum::<f64>()
                / (per * d.len() as f64))
                .sqrt();
            assert!((rms / unit - 0.1).abs() < 0.01, "{model:?}: {}", rms / unit);
            if model == NoiseModel::AlongNormals {
                for k in 0..seq.n_frames() {
                    let n = vertex_normals(&seq, k);
                    for i in 0..seq.n_vertices() {
                        let o = d[k * seq.n_vertices() + i];
                        let c = geometry::norm(geometry::cross(o, n[i]));
                        assert!(c <= 1e-12 * unit, "offset not along the normal: {c}");
                    }
                }
            }
        }
        let bad = Noise {
            model: NoiseModel::Isotropic,
            level: f64::NAN,
            seed: 0,
        };
        assert!(bad.offsets(&seq).is_err());
    }
}
