//! Static ARAP on one frame (Sorkine & Alexa 2007): the key-frame editor.
//!
//! Energy `sum_i sum_j w_ij |(p'_i - p'_j) - R_i (p_i - p_j)|^2` with the
//! clamped cotangent weights of the frame (`cot/2` per triangle corner,
//! summed per edge, then `max(w, 0)`: SPEC §6 Choice), over the region of
//! interest; vertices outside it keep their positions. Handles are
//! soft-anchored to their targets and, by default, the ROI boundary to its
//! rest positions, with the same penalty rule as the space-time editor.
//!
//! [`KeyFrameMethod::SrArap`] adds the rotation-smoothness term of SR-ARAP
//! (Levi & Gotsman 2015; see `rotation_smoothness`), which keeps thin parts
//! from twisting and collapsing under large edits.

use std::sync::Arc;

use super::defaults::{
    DEFAULT_ANDERSON_HISTORY, DEFAULT_MAX_ITERATIONS, DEFAULT_OBJECTIVE_TOLERANCE,
    DEFAULT_RELATIVE_TOLERANCE, DEFAULT_SR_ALPHA, check_anderson, default_kappa, name_kappa,
};
use super::graph::Graph;
use super::progress::{ArapStats, Progress};
use super::region::Region;
use super::rotation_smoothness::RotationSmoothness;
use super::solver::{Iterate, Prepared, SolveInput, solve};
use crate::connectivity::Connectivity;
use crate::error::{Error, ErrorKind, Result};
use crate::factor::FactorProgress;
use crate::geometry::{self, Vec3};

/// How a key frame given as handles is edited.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum KeyFrameMethod {
    /// Static ARAP (Sorkine & Alexa 2007).
    #[default]
    Arap,
    /// SR-ARAP (Levi & Gotsman 2015): ARAP plus `alpha A / d_a` times the
    /// squared Frobenius distance of each rotation to its neighbours'
    /// (`A`: surface area of the frame, `d_a`: valence). `alpha`
    /// dimensionless, finite, `>= 0` ([`DEFAULT_SR_ALPHA`] as CGAL's
    /// `SRE_ARAP`); 0 gives ARAP.
    SrArap {
        /// Weight of the rotation-smoothness term.
        alpha: f64,
    },
}

impl KeyFrameMethod {
    /// SR-ARAP with [`DEFAULT_SR_ALPHA`].
    pub fn sr_arap() -> Self {
        KeyFrameMethod::SrArap {
            alpha: DEFAULT_SR_ALPHA,
        }
    }

    /// Errors ([`ErrorKind::InvalidArgument`]) for a negative or non-finite alpha.
    pub fn check(&self) -> Result<()> {
        match *self {
            KeyFrameMethod::SrArap { alpha } if !(alpha.is_finite() && alpha >= 0.0) => {
                Err(Error::invalid_argument(format!(
                    "SR-ARAP alpha must be finite and >= 0, got {alpha}"
                )))
            }
            _ => Ok(()),
        }
    }
}

/// Options of [`FrameEditor::new`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameEditOptions {
    /// Penalty weight of the soft anchors; `None`: [`crate::DEFAULT_KAPPA_SCALE`]
    /// times the mean diagonal of the frame's cotangent stiffness over the ROI.
    pub kappa: Option<f64>,
    /// Stop when no coordinate changes by more than this; `None`:
    /// [`DEFAULT_RELATIVE_TOLERANCE`] times the frame's bounding-box diagonal.
    pub tolerance: Option<f64>,
    /// Iteration limit (after the initial guess).
    pub max_iterations: usize,
    /// Anchor ROI vertices with a neighbour outside the ROI at their rest positions.
    pub anchor_roi_boundary: bool,
    /// ARAP (default) or SR-ARAP.
    pub method: KeyFrameMethod,
    /// Also stop when the penalised objective decreased over an iteration
    /// by less than this fraction of its value (dimensionless, finite,
    /// `>= 0`; `0` turns the rule off); `None`: [`DEFAULT_OBJECTIVE_TOLERANCE`].
    pub objective_tolerance: Option<f64>,
    /// Anderson acceleration with this history (`0`: off); default
    /// [`crate::DEFAULT_ANDERSON_HISTORY`].
    pub anderson: usize,
}

impl Default for FrameEditOptions {
    fn default() -> Self {
        FrameEditOptions {
            kappa: None,
            tolerance: None,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            anchor_roi_boundary: true,
            method: KeyFrameMethod::Arap,
            objective_tolerance: None,
            anderson: DEFAULT_ANDERSON_HISTORY,
        }
    }
}

/// The clamped cotangent weights of one frame: for each edge (in
/// `conn.edges()` order) `max(0, sum over its triangles of cot(theta)/2)`,
/// `theta` the angle opposite the edge. `positions`: `V` points.
pub fn cotangent_weights(conn: &Connectivity, positions: &[Vec3]) -> Vec<f64> {
    let mut w = vec![0.0; conn.n_edges()];
    for (tri, edges) in conn.triangles().iter().zip(conn.triangle_edges()) {
        let p = tri.map(|v| positions[v as usize]);
        for c in 0..3 {
            let u = geometry::sub(p[(c + 1) % 3], p[c]);
            let v = geometry::sub(p[(c + 2) % 3], p[c]);
            let cot = geometry::dot(u, v) / geometry::norm(geometry::cross(u, v));
            w[edges[c] as usize] += 0.5 * cot;
        }
    }
    w.iter_mut().for_each(|x| *x = x.max(0.0));
    w
}

/// A prepared static edit of one frame: region of interest and handle
/// vertices fixed, the system factorised; [`FrameEditor::deform`] then takes
/// any targets for the handles without refactorising.
pub struct FrameEditor {
    rest: Vec<Vec3>,
    region: Region,
    /// Handle vertices (global indices), in the order targets are given.
    handles: Vec<u32>,
    /// Per anchored unknown (in the solver's order): `Some(h)` for handle
    /// `h`, `None` for a boundary vertex anchored at rest.
    anchor_source: Vec<Option<usize>>,
    prepared: Prepared,
    /// The SR-ARAP term, `None` for ARAP.
    smoothness: Option<RotationSmoothness>,
    iteration: Iteration,
}

/// How a [`FrameEditor`] iterates: what its factorisation does not depend on.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Iteration {
    tolerance: f64,
    objective_tolerance: f64,
    max_iterations: usize,
    anderson: usize,
}

impl Iteration {
    /// The settings of `options` for the frame `rest`, checked (the default
    /// tolerance is relative to the frame's bounding-box diagonal).
    fn new(rest: &[Vec3], options: &FrameEditOptions) -> Result<Iteration> {
        let tolerance = options.tolerance.unwrap_or_else(|| {
            let (lo, hi) = geometry::bounding_box(rest);
            DEFAULT_RELATIVE_TOLERANCE * geometry::norm(geometry::sub(hi, lo))
        });
        check_tolerance(tolerance)?;
        let objective_tolerance = options
            .objective_tolerance
            .unwrap_or(DEFAULT_OBJECTIVE_TOLERANCE);
        check_tolerance(objective_tolerance)?;
        check_anderson(options.anderson)?;
        Ok(Iteration {
            tolerance,
            objective_tolerance,
            max_iterations: options.max_iterations,
            anderson: options.anderson,
        })
    }
}

impl FrameEditor {
    /// Prepares the static edit of the frame `rest` (`V` points) on `conn`:
    /// region of interest `roi` (`None`: all vertices), `handles` (distinct
    /// ROI vertices).
    ///
    /// Errors: an invalid ROI, handle or SR-ARAP alpha ([`ErrorKind::InvalidArgument`]); a
    /// part of the ROI that neither a handle nor the boundary anchors
    /// ([`ErrorKind::Unanchored`]); factorisation failures.
    pub fn new(
        conn: &Arc<Connectivity>,
        rest: &[Vec3],
        roi: Option<&[u32]>,
        handles: &[u32],
        options: &FrameEditOptions,
    ) -> Result<FrameEditor> {
        Self::with_progress(conn, rest, roi, handles, options, None)
    }

    /// [`new`](Self::new), reporting its factorisation to `progress` (see
    /// [`Factor::new_with_progress`](crate::Factor::new_with_progress));
    /// `false` cancels ([`ErrorKind::Cancelled`]).
    pub(crate) fn with_progress(
        conn: &Arc<Connectivity>,
        rest: &[Vec3],
        roi: Option<&[u32]>,
        handles: &[u32],
        options: &FrameEditOptions,
        progress: Option<&mut dyn FnMut(FactorProgress) -> bool>,
    ) -> Result<FrameEditor> {
        if rest.len() != conn.n_vertices() {
            return Err(Error::new(
                ErrorKind::DimensionMismatch,
                format!("frame has {} points, V = {}", rest.len(), conn.n_vertices()),
            ));
        }
        options.method.check()?;
        let region = Region::new(conn, roi)?;
        let is_handle = handle_flags(&region, handles)?;
        let weights = cotangent_weights(conn, rest);
        let edges: Vec<(u32, u32, f64)> = region
            .edges(conn)
            .into_iter()
            .filter(|&(_, _, e)| weights[e] > 0.0)
            .map(|(a, b, e)| (a, b, weights[e]))
            .collect();
        let graph = Graph::from_edges(region.len(), &edges);
        let handle_rank: Vec<Option<usize>> = {
            let mut h = vec![None; region.len()];
            for (k, &v) in handles.iter().enumerate() {
                h[region.local[v as usize] as usize] = Some(k);
            }
            h
        };
        let mut anchors = Vec::new();
        let mut anchor_source = Vec::new();
        for r in 0..region.len() {
            if is_handle[r] {
                anchors.push(r as u32);
                anchor_source.push(handle_rank[r]);
            } else if options.anchor_roi_boundary && region.boundary[r] {
                anchors.push(r as u32);
                anchor_source.push(None);
            }
        }
        let kappa = match options.kappa {
            Some(k) => k,
            None => default_kappa(mean_diagonal(conn, &weights, &region), "region of interest")?,
        };
        let describe = |r: usize| format!("vertex {}", region.vertices[r]);
        let prepared = Prepared::new(graph, anchors, kappa, None, &describe, progress)
            .map_err(|e| name_kappa(e, kappa, options.kappa.is_none()))?;
        let iteration = Iteration::new(rest, options)?;
        let smoothness = match options.method {
            KeyFrameMethod::Arap => None,
            KeyFrameMethod::SrArap { alpha } => {
                Some(RotationSmoothness::new(conn, &region, rest, alpha))
            }
        };
        Ok(FrameEditor {
            rest: rest.to_vec(),
            region,
            handles: handles.to_vec(),
            anchor_source,
            prepared,
            smoothness,
            iteration,
        })
    }

    /// Replaces the iteration's settings with those of `options` (its
    /// tolerances, iteration limit and Anderson history; the other fields
    /// are ignored), keeping the factorisation. Nothing changes on error.
    pub(crate) fn set_iteration(&mut self, options: &FrameEditOptions) -> Result<()> {
        self.iteration = Iteration::new(&self.rest, options)?;
        Ok(())
    }

    /// The handle vertices, in the order [`FrameEditor::deform`] takes targets.
    pub fn handles(&self) -> &[u32] {
        &self.handles
    }

    /// Seconds spent factorising in [`FrameEditor::new`].
    pub fn factor_seconds(&self) -> f64 {
        self.prepared.factor_seconds
    }

    /// Deforms the frame so that handle `h` moves to `targets[h]` (one target
    /// per handle). Returns all `V` positions (rest outside the ROI) and the
    /// statistics. `progress` as in the space-time session.
    pub fn deform(
        &self,
        targets: &[Vec3],
        progress: Option<&mut dyn FnMut(Progress) -> bool>,
    ) -> Result<(Vec<Vec3>, ArapStats)> {
        let (out, _, stats) = self.deform_from(targets, None, progress)?;
        Ok((out, stats))
    }

    /// [`FrameEditor::deform`] started from where an earlier deform of this
    /// editor ended (`start`; `None`: cold), also returning where this one ended.
    pub(crate) fn deform_from(
        &self,
        targets: &[Vec3],
        start: Option<&Iterate<3>>,
        progress: Option<&mut dyn FnMut(Progress) -> bool>,
    ) -> Result<(Vec<Vec3>, Iterate<3>, ArapStats)> {
        if targets.len() != self.handles.len() {
            return Err(Error::new(
                ErrorKind::DimensionMismatch,
                format!(
                    "{} targets for {} handles",
                    targets.len(),
                    self.handles.len()
                ),
            ));
        }
        if let Some(h) = targets
            .iter()
            .position(|t| t.iter().any(|c| !c.is_finite()))
        {
            return Err(Error::invalid_argument(format!(
                "target of handle {h} (vertex {}) is not finite",
                self.handles[h]
            )));
        }
        let rest: Vec<Vec3> = self
            .region
            .vertices
            .iter()
            .map(|&i| self.rest[i as usize])
            .collect();
        let anchor_targets: Vec<Vec3> = self
            .prepared
            .anchors()
            .iter()
            .zip(&self.anchor_source)
            .map(|(&r, src)| src.map_or(rest[r as usize], |h| targets[h]))
            .collect();
        let input = SolveInput {
            rest: &rest,
            targets: &anchor_targets,
            solved: 0..3,
            spatial: 0..3,
            tolerance: self.iteration.tolerance,
            objective_tolerance: self.iteration.objective_tolerance,
            start,
            max_iterations: self.iteration.max_iterations,
            rotation_smoothness: self.smoothness.as_ref(),
            anderson: self.iteration.anderson,
        };
        let (end, mut stats) = solve(&self.prepared, &input, progress)?;
        stats.check_finite(&end.points, "static ARAP")?;
        stats.kappa = self.prepared.kappa();
        let mut out = self.rest.clone();
        for (&i, p) in self.region.vertices.iter().zip(&end.points) {
            out[i as usize] = *p;
        }
        Ok((out, end, stats))
    }
}

/// `is_handle[r]` per ROI vertex; errors for handles outside the ROI or repeated.
fn handle_flags(region: &Region, handles: &[u32]) -> Result<Vec<bool>> {
    if handles.is_empty() {
        return Err(Error::invalid_argument(
            "no handles: a static edit needs at least one handle vertex",
        ));
    }
    let mut is_handle = vec![false; region.len()];
    for &h in handles {
        if h as usize >= region.local.len() {
            return Err(Error::invalid_argument(format!(
                "handle vertex {h} is out of range (V = {})",
                region.local.len()
            )));
        }
        if !region.contains(h as usize) {
            return Err(Error::invalid_argument(format!(
                "handle vertex {h} is not in the region of interest"
            )));
        }
        let r = region.local[h as usize] as usize;
        if is_handle[r] {
            return Err(Error::invalid_argument(format!(
                "handle vertex {h} is given twice"
            )));
        }
        is_handle[r] = true;
    }
    Ok(is_handle)
}

/// Mean over the ROI of the diagonal of the frame's whole stiffness `-W+`
/// (edges leaving the ROI included, as SPEC §6 defines the default kappa).
fn mean_diagonal(conn: &Connectivity, weights: &[f64], region: &Region) -> f64 {
    let mut diag = vec![0.0; conn.n_vertices()];
    for (&[i, j], &w) in conn.edges().iter().zip(weights) {
        diag[i as usize] += w;
        diag[j as usize] += w;
    }
    let sum: f64 = region.vertices.iter().map(|&i| diag[i as usize]).sum();
    sum / region.len() as f64
}

pub(crate) fn check_tolerance(tolerance: f64) -> Result<()> {
    if tolerance.is_finite() && tolerance >= 0.0 {
        Ok(())
    } else {
        Err(Error::invalid_argument(format!(
            "tolerance must be finite and >= 0, got {tolerance}"
        )))
    }
}
