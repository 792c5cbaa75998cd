//! The weighting comparison of the paper's Fig. 4 (§5.5): one space-time
//! ARAP edit of a bending bar with a deliberately non-uniform tessellation,
//! solved with each [`Weighting`], and the edge-length distortion each one
//! leaves ([`mean_relative_edge_distortion`]).
//!
//! The edit: the whole of one frame (the key frame) is rotated about the
//! `z` axis through its centroid and translated, and given to the session as
//! a whole edited frame; the region of interest is the whole bar, the window
//! all frames, whose first and last frames stay anchored at rest (the
//! default). Every other frame is free to follow the key frame as the
//! weights dictate. A rigid edit of the key frame has no edge-length
//! distortion of its own, so the distortion is measured over the other frames.

use std::sync::Arc;

use super::distortion::mean_relative_edge_distortion;
use meshseq::MeshSequence;
use meshseq::Weighting;
use meshseq::geometry::Vec3;
use meshseq::{ArapOptions, ArapSession, ArapStats, KeyFrame, Result};
use meshseq::{BarShape, BarTessellation};

/// The experiment's parameters (the defaults are the ones of
/// `docs/compare-weights.png`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WeightingComparison {
    /// The bar (default: 10 vertices around, 17 rings, 172 vertices as the
    /// paper's bar; gaps graded 8:1 along and 4:1 around).
    pub shape: BarShape,
    /// Number of frames `K` (default 11, times `0..K-1`).
    pub n_frames: usize,
    /// Bend of the last frame in radians; frame `k` is bent by
    /// `max_angle * k / (K-1)` (default `pi/2`).
    pub max_angle: f64,
    /// The edited frame (default 6, as in the paper).
    pub key_frame: usize,
    /// Rotation of the key frame about the `z` axis through its centroid, in
    /// degrees, positive counter-clockwise seen from +z (default -30: towards
    /// the right, +x).
    pub rotation_degrees: f64,
    /// Translation of the key frame after the rotation (default `(0.3, 0, 0)`,
    /// to the right by 30% of the bar's length).
    pub translation: Vec3,
    /// ARAP stopping tolerance relative to the rest bounding-box diagonal
    /// (default `1e-5`, a hundred times tighter than the library's default,
    /// so the distortions are those of the converged edits rather than of
    /// the stopping rule: at `1e-3` the DEC edit stops at 0.00125 on its way
    /// to 0.00081).
    pub relative_tolerance: f64,
    /// ARAP iteration limit (default 5000; the DEC edit needs about 830).
    pub max_iterations: usize,
}

impl Default for WeightingComparison {
    fn default() -> Self {
        WeightingComparison {
            shape: BarShape {
                n_around: 10,
                n_along: 17,
                tessellation: BarTessellation::Graded {
                    along: 8.0,
                    around: 4.0,
                },
                ..BarShape::default()
            },
            n_frames: 11,
            max_angle: std::f64::consts::FRAC_PI_2,
            key_frame: 6,
            rotation_degrees: -30.0,
            translation: [0.3, 0.0, 0.0],
            relative_tolerance: 1e-5,
            max_iterations: 5000,
        }
    }
}

/// What one weighting did with the edit.
#[derive(Debug, Clone)]
pub struct ComparisonRun {
    /// The weighting used.
    pub weighting: Weighting,
    /// The edited sequence, `K x V` points, frame-major.
    pub positions: Vec<Vec3>,
    /// The solver's statistics.
    pub stats: ArapStats,
    /// Mean relative edge-length distortion over
    /// [`WeightingComparison::measured_frames`] (dimensionless).
    pub distortion: f64,
}

impl WeightingComparison {
    /// The rest sequence: the bar bending from straight to `max_angle`.
    pub fn sequence(&self) -> Result<MeshSequence> {
        self.shape.bending_sequence(self.n_frames, self.max_angle)
    }

    /// The key frame: frame [`key_frame`](Self::key_frame) of `seq`
    /// rotated about its centroid and translated, as a whole frame.
    pub fn key_frame(&self, seq: &MeshSequence) -> KeyFrame {
        let rest = seq.frame(self.key_frame);
        let n = rest.len() as f64;
        let centroid = rest
            .iter()
            .fold([0.0; 3], |c, p| [c[0] + p[0], c[1] + p[1], c[2] + p[2]])
            .map(|c| c / n);
        let (sin, cos) = self.rotation_degrees.to_radians().sin_cos();
        let t = self.translation;
        let positions = rest
            .iter()
            .map(|p| {
                let (x, y) = (p[0] - centroid[0], p[1] - centroid[1]);
                [
                    centroid[0] + cos * x - sin * y + t[0],
                    centroid[1] + sin * x + cos * y + t[1],
                    p[2] + t[2],
                ]
            })
            .collect();
        KeyFrame::Frame {
            frame: self.key_frame,
            positions,
        }
    }

    /// The frames the distortion is measured over: all but the key frame.
    pub fn measured_frames(&self) -> Vec<usize> {
        (0..self.n_frames)
            .filter(|&k| k != self.key_frame)
            .collect()
    }

    /// The three schemes of Fig. 4: DEC with beta 1, uniform, and uniform
    /// with Gaussian temporal weights (default sigma and radius).
    pub fn weightings() -> [Weighting; 3] {
        [
            Weighting::Dec,
            Weighting::Uniform,
            Weighting::uniform_gaussian_time(),
        ]
    }

    /// The session options for `weighting` on `seq`: beta 1, the
    /// comparison's tolerance and iteration limit, everything else default
    /// (time free, window ends anchored).
    pub fn options(&self, seq: &MeshSequence, weighting: Weighting) -> ArapOptions {
        ArapOptions {
            beta: 1.0,
            weighting,
            tolerance: Some(self.relative_tolerance * seq.bounding_box_diagonal()),
            max_iterations: self.max_iterations,
            ..ArapOptions::default()
        }
    }

    /// Runs the edit on `seq` (from [`sequence`](Self::sequence)) with
    /// `weighting` and measures its distortion.
    pub fn run(&self, seq: &Arc<MeshSequence>, weighting: Weighting) -> Result<ComparisonRun> {
        let mut session = ArapSession::new(seq.clone(), self.options(seq, weighting))?;
        session.set_key_frames(vec![self.key_frame(seq)])?;
        let stats = session.deform(None)?;
        let positions = session.positions().to_vec();
        let distortion = mean_relative_edge_distortion(seq, &positions, &self.measured_frames())?;
        Ok(ComparisonRun {
            weighting,
            positions,
            stats,
            distortion,
        })
    }
}
