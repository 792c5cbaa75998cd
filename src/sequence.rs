//! A temporally coherent mesh sequence: one validated connectivity, `K`
//! frames of vertex positions and strictly increasing frame times (SPEC §1).

use std::sync::Arc;

use rayon::prelude::*;

use crate::connectivity::Connectivity;
use crate::error::{Error, ErrorKind, Result, checked_mul, try_vec};
use crate::geometry::{self, Vec3};

/// Relative threshold of SPEC §1: a triangle is degenerate at a frame when
/// `|e1 x e2| <= DEGENERACY_TOLERANCE * l_max^2` and collapses inside an
/// interval when `min_lambda |n(lambda)| <= DEGENERACY_TOLERANCE * max(|n(0)|, |n(1)|)`.
pub const DEGENERACY_TOLERANCE: f64 = 1e-12;

/// What to do with a triangle that has zero area at a frame or collapses
/// between two frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DegeneratePolicy {
    /// Reject the input with a named error (default).
    #[default]
    Fail,
    /// Accept it; operators give the triangle zero weight on the affected
    /// frame or interval.
    Skip,
}

/// Options of [`MeshSequence::new`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SequenceOptions {
    /// Zero-area and collapsing triangles.
    pub degenerate: DegeneratePolicy,
}

/// The degenerate (triangle, frame) and (triangle, interval) pairs accepted
/// under [`DegeneratePolicy::Skip`], each list sorted by (frame, triangle).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Degeneracies {
    /// `(frame, triangle)` pairs with zero area.
    pub zero_area: Vec<(u32, u32)>,
    /// `(interval k, triangle)` pairs collapsing between frames `k` and `k+1`.
    pub collapsing: Vec<(u32, u32)>,
}

impl Degeneracies {
    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.zero_area.is_empty() && self.collapsing.is_empty()
    }
}

/// A validated mesh sequence. Positions are frame-major: vertex `i` of frame
/// `k` is `positions()[k * V + i]`.
#[derive(Debug, Clone)]
pub struct MeshSequence {
    connectivity: Arc<Connectivity>,
    n_frames: usize,
    positions: Vec<Vec3>,
    times: Vec<f64>,
    degeneracies: Degeneracies,
}

impl MeshSequence {
    /// Builds and validates a sequence.
    ///
    /// * `triangles`: `F` triangles over `V = n_vertices` vertices;
    /// * `positions`: `K*V` points, frame-major, `K = positions.len() / V`;
    /// * `times`: `K` strictly increasing finite times, or `None` for `0, 1, ..., K-1`.
    ///
    /// Every violation of SPEC §1 is its own [`ErrorKind`], with a message
    /// naming the triangle, edge, vertex or frame.
    pub fn new(
        n_vertices: usize,
        triangles: Vec<[u32; 3]>,
        positions: Vec<Vec3>,
        times: Option<Vec<f64>>,
        options: SequenceOptions,
    ) -> Result<Self> {
        if n_vertices == 0 {
            return Err(Error::invalid_argument(
                "V=0: a sequence needs at least 3 vertices",
            ));
        }
        if positions.len() % n_vertices != 0 {
            return Err(Error::new(
                ErrorKind::DimensionMismatch,
                format!(
                    "{} positions is not a whole number of frames of V={n_vertices}",
                    positions.len()
                ),
            ));
        }
        let n_frames = positions.len() / n_vertices;
        let connectivity = Connectivity::new(n_vertices, triangles)?;
        Self::with_connectivity(Arc::new(connectivity), n_frames, positions, times, options)
    }

    /// Builds a sequence on an already validated connectivity (shared, not copied).
    pub fn with_connectivity(
        connectivity: Arc<Connectivity>,
        n_frames: usize,
        positions: Vec<Vec3>,
        times: Option<Vec<f64>>,
        options: SequenceOptions,
    ) -> Result<Self> {
        check_frame_count(n_frames)?;
        let n_vertices = connectivity.n_vertices();
        let expected = checked_mul(n_frames, n_vertices, "K*V")?;
        if positions.len() != expected {
            return Err(Error::new(
                ErrorKind::DimensionMismatch,
                format!("expected K*V={expected} positions, got {}", positions.len()),
            ));
        }
        check_positions(&positions, n_vertices)?;
        let times = match times {
            Some(t) => t,
            None => (0..n_frames).map(|k| k as f64).collect(),
        };
        check_times(&times, n_frames)?;
        let mut sequence = MeshSequence {
            connectivity,
            n_frames,
            positions,
            times,
            degeneracies: Degeneracies::default(),
        };
        sequence.degeneracies = sequence.find_degeneracies();
        if options.degenerate == DegeneratePolicy::Fail {
            sequence.reject_degeneracies()?;
        }
        Ok(sequence)
    }

    /// Number of vertices `V`.
    pub fn n_vertices(&self) -> usize {
        self.connectivity.n_vertices()
    }

    /// Number of triangles `F`.
    pub fn n_triangles(&self) -> usize {
        self.connectivity.n_triangles()
    }

    /// Number of frames `K`.
    pub fn n_frames(&self) -> usize {
        self.n_frames
    }

    /// The shared connectivity.
    pub fn connectivity(&self) -> &Arc<Connectivity> {
        &self.connectivity
    }

    /// All positions, `K*V` points, frame-major.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The `V` positions of frame `k` (`k < K`).
    pub fn frame(&self, k: usize) -> &[Vec3] {
        let v = self.n_vertices();
        &self.positions[k * v..(k + 1) * v]
    }

    /// The `K` frame times.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// Degenerate triangles accepted under [`DegeneratePolicy::Skip`] (empty otherwise).
    pub fn degeneracies(&self) -> &Degeneracies {
        &self.degeneracies
    }

    /// Whether triangle `f` has zero area at frame `k`.
    pub fn is_zero_area(&self, k: usize, f: usize) -> bool {
        self.degeneracies
            .zero_area
            .binary_search(&(k as u32, f as u32))
            .is_ok()
    }

    /// Whether triangle `f` collapses between frames `k` and `k+1`.
    pub fn is_collapsing(&self, k: usize, f: usize) -> bool {
        self.degeneracies
            .collapsing
            .binary_search(&(k as u32, f as u32))
            .is_ok()
    }

    /// Axis-aligned bounding box `(min, max)` of all positions of all frames.
    pub fn bounding_box(&self) -> (Vec3, Vec3) {
        geometry::bounding_box(&self.positions)
    }

    /// Length of the bounding box diagonal (the unit of relative tolerances).
    pub fn bounding_box_diagonal(&self) -> f64 {
        let (lo, hi) = self.bounding_box();
        geometry::norm(geometry::sub(hi, lo))
    }

    /// The mean length of the mesh edges over all edges of all frames (the
    /// model's length unit: noise levels and relative parameters are given in
    /// it). Summed frame by frame in a fixed order, so it does not depend on
    /// the thread count.
    pub fn mean_edge_length(&self) -> f64 {
        let total: f64 = (0..self.n_frames).map(|k| self.edge_length_sum(k)).sum();
        total / (self.connectivity.n_edges() * self.n_frames) as f64
    }

    /// The mean length of the mesh edges in frame `k` alone.
    pub(crate) fn frame_mean_edge_length(&self, k: usize) -> f64 {
        self.edge_length_sum(k) / self.connectivity.n_edges() as f64
    }

    /// The lengths of the edges of frame `k`, summed in edge order.
    fn edge_length_sum(&self, k: usize) -> f64 {
        let p = self.frame(k);
        self.connectivity
            .edges()
            .iter()
            .map(|&[i, j]| geometry::norm(geometry::sub(p[i as usize], p[j as usize])))
            .sum()
    }

    /// The mean frame interval `(t[K-1] - t[0]) / (K-1)` (the time unit).
    pub fn mean_frame_interval(&self) -> f64 {
        (self.times[self.n_frames - 1] - self.times[0]) / (self.n_frames - 1) as f64
    }

    /// A copy of this sequence with other positions (same connectivity, same times).
    pub fn with_positions(&self, positions: Vec<Vec3>, options: SequenceOptions) -> Result<Self> {
        Self::with_connectivity(
            self.connectivity.clone(),
            self.n_frames,
            positions,
            Some(self.times.clone()),
            options,
        )
    }

    /// Frames `first..=last` as a sequence of their own: the same
    /// connectivity (shared), positions and times (not shifted), and the
    /// degeneracies of those frames and of the intervals between them,
    /// renumbered from `first`. Nothing is validated again: every frame
    /// passed validation here.
    ///
    /// Errors ([`ErrorKind::InvalidArgument`]): `first > last`, `last >= K`;
    /// [`ErrorKind::TooFewFrames`] when `first == last`.
    pub fn frames(&self, first: usize, last: usize) -> Result<MeshSequence> {
        if first > last || last >= self.n_frames {
            return Err(Error::invalid_argument(format!(
                "frames {first}..={last} are not inside the frames 0..={}",
                self.n_frames - 1
            )));
        }
        check_frame_count(last - first + 1)?;
        let v = self.n_vertices();
        let renumbered = |pairs: &[(u32, u32)], end: usize| -> Vec<(u32, u32)> {
            pairs
                .iter()
                .filter(|&&(k, _)| (first..end).contains(&(k as usize)))
                .map(|&(k, f)| (k - first as u32, f))
                .collect()
        };
        let source = &self.positions[first * v..(last + 1) * v];
        let mut positions = try_vec(source.len(), [0.0; 3])?;
        positions.copy_from_slice(source);
        Ok(MeshSequence {
            connectivity: self.connectivity.clone(),
            n_frames: last - first + 1,
            positions,
            times: self.times[first..=last].to_vec(),
            degeneracies: Degeneracies {
                zero_area: renumbered(&self.degeneracies.zero_area, last + 1),
                collapsing: renumbered(&self.degeneracies.collapsing, last),
            },
        })
    }

    /// This sequence with every coordinate times `2^e` (exact unless a
    /// coordinate leaves the normal range; the same times and flags).
    pub(crate) fn scaled_by_power_of_two(&self, e: i32) -> Result<MeshSequence> {
        let mut positions = try_vec(self.positions.len(), [0.0; 3])?;
        positions
            .par_iter_mut()
            .zip(&self.positions)
            .for_each(|(q, p)| *q = p.map(|x| crate::geometry::times_power_of_two(x, e)));
        Ok(MeshSequence {
            connectivity: self.connectivity.clone(),
            n_frames: self.n_frames,
            positions,
            times: self.times.clone(),
            degeneracies: self.degeneracies.clone(),
        })
    }

    fn find_degeneracies(&self) -> Degeneracies {
        let tris = self.connectivity.triangles();
        let n_tris = tris.len();
        let zero_area: Vec<(u32, u32)> = (0..self.n_frames * n_tris)
            .into_par_iter()
            .filter_map(|idx| {
                let (k, f) = (idx / n_tris, idx % n_tris);
                let p = self.frame(k);
                let t = tris[f].map(|v| p[v as usize]);
                geometry::is_degenerate(t, DEGENERACY_TOLERANCE).then_some((k as u32, f as u32))
            })
            .collect();
        let collapsing: Vec<(u32, u32)> = (0..(self.n_frames - 1) * n_tris)
            .into_par_iter()
            .filter_map(|idx| {
                let (k, f) = (idx / n_tris, idx % n_tris);
                let (p0, p1) = (self.frame(k), self.frame(k + 1));
                let a = tris[f].map(|v| p0[v as usize]);
                let b = tris[f].map(|v| p1[v as usize]);
                let skip = geometry::is_degenerate(a, DEGENERACY_TOLERANCE)
                    || geometry::is_degenerate(b, DEGENERACY_TOLERANCE);
                (!skip && geometry::collapses_between(a, b, DEGENERACY_TOLERANCE))
                    .then_some((k as u32, f as u32))
            })
            .collect();
        Degeneracies {
            zero_area,
            collapsing,
        }
    }

    fn reject_degeneracies(&self) -> Result<()> {
        if let Some(&(k, f)) = self.degeneracies.zero_area.first() {
            let v = self.connectivity.n_vertices();
            let t = self.connectivity.triangles()[f as usize]
                .map(|i| self.positions[k as usize * v + i as usize]);
            let (e1, e2) = (geometry::sub(t[1], t[0]), geometry::sub(t[2], t[0]));
            let squares = [geometry::dot(e1, e1), geometry::dot(e2, e2)];
            if squares.iter().any(|x| !x.is_finite()) {
                return Err(Error::new(
                    ErrorKind::NonFinitePosition,
                    format!(
                        "triangle {f} in frame {k} is not representable: the squared lengths \
                         of its edges overflow double precision (corners {t:?}); scale the \
                         coordinates down"
                    ),
                ));
            }
            return Err(Error::new(
                ErrorKind::ZeroAreaTriangle,
                format!("triangle {f} has zero area in frame {k}"),
            ));
        }
        if let Some(&(k, f)) = self.degeneracies.collapsing.first() {
            return Err(Error::new(
                ErrorKind::CollapsingTriangle,
                format!("triangle {f} collapses between frames {k} and {}", k + 1),
            ));
        }
        Ok(())
    }
}

fn check_frame_count(n_frames: usize) -> Result<()> {
    if n_frames < 2 {
        return Err(Error::new(
            ErrorKind::TooFewFrames,
            format!("K={n_frames}: at least 2 frames are needed"),
        ));
    }
    Ok(())
}

fn check_positions(positions: &[Vec3], n_vertices: usize) -> Result<()> {
    let bad = positions
        .par_iter()
        .position_first(|p| p.iter().any(|c| !c.is_finite()));
    if let Some(idx) = bad {
        let p = positions[idx];
        let c = p.iter().position(|c| !c.is_finite()).unwrap_or(0);
        let what = if p[c].is_nan() {
            "a NaN"
        } else {
            "an infinite"
        };
        return Err(Error::new(
            ErrorKind::NonFinitePosition,
            format!(
                "frame {} vertex {} has {what} coordinate ({})",
                idx / n_vertices,
                idx % n_vertices,
                ["x", "y", "z"][c]
            ),
        ));
    }
    Ok(())
}

fn check_times(times: &[f64], n_frames: usize) -> Result<()> {
    if times.len() != n_frames {
        return Err(Error::new(
            ErrorKind::DimensionMismatch,
            format!("expected K={n_frames} times, got {}", times.len()),
        ));
    }
    if let Some(k) = times.iter().position(|t| !t.is_finite()) {
        return Err(Error::new(
            ErrorKind::NonFiniteTime,
            format!("t[{k}]={} is not finite", times[k]),
        ));
    }
    if let Some(k) = (1..n_frames).find(|&k| times[k] <= times[k - 1]) {
        return Err(Error::new(
            ErrorKind::TimesNotIncreasing,
            format!(
                "times must increase: t[{k}]={} after t[{}]={}",
                times[k],
                k - 1,
                times[k - 1]
            ),
        ));
    }
    Ok(())
}
