//! The rotation-smoothness term of SR-ARAP (Levi & Gotsman 2015), in the
//! form CGAL's `Surface_mesh_deformation` (`SRE_ARAP`) uses:
//!
//! `E_SR(X', R) = E(X', R) + sum_a c_a sum_{b in N(a)} |R_a - R_b|_F^2`,
//! `c_a = alpha A / d_a`,
//!
//! `A` the total surface area of the rest frame (all triangles, ROI or not),
//! `d_a` the number of mesh edges at vertex `a` (all of them, whatever their
//! weight), `N(a)` its mesh neighbours inside the ROI (zero-weight edges
//! included). The global step is unchanged; the local step fits `R_a` with
//! its neighbours' rotations held, i.e. maximises `tr(R_a S_a)` with
//! `S_a += c_a sum_b R_b^T`. The neighbours' rotations are those of the
//! previous iteration (Jacobi), so the result does not depend on the order
//! or the thread count.

use super::graph::Graph;
use super::region::Region;
use super::rotation::Mat;
use crate::connectivity::Connectivity;
use crate::geometry::{self, Vec3};

/// The coupling of neighbouring rotations over the ROI unknowns.
pub(crate) struct RotationSmoothness {
    /// Mesh neighbours inside the ROI (local numbering; weights unused).
    neighbours: Graph,
    /// `c_a = alpha A / d_a` per ROI unknown (area units).
    coefficient: Vec<f64>,
}

impl RotationSmoothness {
    /// The term for `region` of the frame `rest` (`V` points) on `conn`
    /// with weight `alpha` (dimensionless, finite, `>= 0`).
    pub fn new(conn: &Connectivity, region: &Region, rest: &[Vec3], alpha: f64) -> Self {
        let area: f64 = conn
            .triangles()
            .iter()
            .map(|t| geometry::triangle_area(t.map(|v| rest[v as usize])))
            .sum();
        let mut degree = vec![0usize; conn.n_vertices()];
        for &[i, j] in conn.edges() {
            degree[i as usize] += 1;
            degree[j as usize] += 1;
        }
        let edges: Vec<(u32, u32, f64)> = region
            .edges(conn)
            .into_iter()
            .map(|(a, b, _)| (a, b, 1.0))
            .collect();
        let coefficient = region
            .vertices
            .iter()
            .map(|&i| alpha * area / degree[i as usize].max(1) as f64)
            .collect();
        RotationSmoothness {
            neighbours: Graph::from_edges(region.len(), &edges),
            coefficient,
        }
    }

    /// Number of unknowns it couples.
    pub fn n(&self) -> usize {
        self.coefficient.len()
    }

    /// Adds `c_a sum_b R_b^T` to the covariance `s` of unknown `a`
    /// (`rot`: the rotations of the previous iteration, one per unknown).
    pub fn add_to_covariance<const D: usize>(&self, a: usize, rot: &[Mat<D>], s: &mut Mat<D>) {
        let c = self.coefficient[a];
        for (b, _) in self.neighbours.edges(a) {
            for (r, row) in s.iter_mut().enumerate() {
                for (col, x) in row.iter_mut().enumerate() {
                    *x += c * rot[b][col][r];
                }
            }
        }
    }

    /// `c_a sum_b |R_a - R_b|_F^2`: unknown `a`'s share of the term.
    pub fn energy_at<const D: usize>(&self, a: usize, rot: &[Mat<D>]) -> f64 {
        let mut e = 0.0;
        for (b, _) in self.neighbours.edges(a) {
            for (ra, rb) in rot[a].iter().zip(&rot[b]) {
                e += ra.iter().zip(rb).map(|(x, y)| (x - y).powi(2)).sum::<f64>();
            }
        }
        self.coefficient[a] * e
    }
}
