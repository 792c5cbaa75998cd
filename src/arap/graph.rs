//! The weighted graph the ARAP iterations run on: the unknowns (vertices of
//! one frame, or vertex-frames of a window) and their symmetric, clamped
//! (`>= 0`) edge weights. The iteration ([`super::solver`]) and SR-ARAP's
//! rotation-smoothness term ([`super::rotation_smoothness`]) both read it.

use crate::error::Result;
use crate::sparse::{CsrMatrix, SparsityPattern};

/// A symmetric weighted graph over `n` unknowns in CSR form: the neighbours
/// of `a` are `neighbours[offsets[a]..offsets[a+1]]`, strictly increasing,
/// with weights `weights[..]` (`w_ab = w_ba >= 0`).
#[derive(Debug, Clone)]
pub(crate) struct Graph {
    pub offsets: Vec<usize>,
    pub neighbours: Vec<u32>,
    pub weights: Vec<f64>,
}

impl Graph {
    /// Builds the graph from undirected edges `(a, b, w)` (`a != b`, each edge once).
    pub fn from_edges(n: usize, edges: &[(u32, u32, f64)]) -> Graph {
        let mut counts = vec![0usize; n + 1];
        for &(a, b, _) in edges {
            counts[a as usize + 1] += 1;
            counts[b as usize + 1] += 1;
        }
        for i in 0..n {
            counts[i + 1] += counts[i];
        }
        let mut fill = counts.clone();
        let mut entries = vec![(0u32, 0.0f64); counts[n]];
        for &(a, b, w) in edges {
            entries[fill[a as usize]] = (b, w);
            fill[a as usize] += 1;
            entries[fill[b as usize]] = (a, w);
            fill[b as usize] += 1;
        }
        for a in 0..n {
            entries[counts[a]..counts[a + 1]].sort_by_key(|e| e.0);
        }
        Graph {
            offsets: counts,
            neighbours: entries.iter().map(|e| e.0).collect(),
            weights: entries.iter().map(|e| e.1).collect(),
        }
    }

    /// Number of unknowns.
    pub fn n(&self) -> usize {
        self.offsets.len() - 1
    }

    /// `(neighbour, weight)` pairs of unknown `a`.
    pub fn edges(&self, a: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let r = self.offsets[a]..self.offsets[a + 1];
        self.neighbours[r.clone()]
            .iter()
            .zip(&self.weights[r])
            .map(|(&b, &w)| (b as usize, w))
    }

    /// `-L` as a CSR matrix (the negative semi-definite stiffness the factor
    /// module takes): off-diagonals `w_ab`, diagonal `-sum_b w_ab`.
    pub fn negative_laplacian(&self) -> Result<CsrMatrix> {
        let n = self.n();
        let mut indptr = Vec::with_capacity(n + 1);
        let mut indices = Vec::with_capacity(self.neighbours.len() + n);
        let mut values = Vec::with_capacity(self.neighbours.len() + n);
        indptr.push(0);
        for a in 0..n {
            // Row a in increasing column order: neighbours below a, the
            // diagonal, neighbours above a.
            let diag: f64 = self.edges(a).map(|(_, w)| -w).sum();
            let mut diagonal_pending = true;
            for (b, w) in self.edges(a) {
                if diagonal_pending && b > a {
                    indices.push(a as u32);
                    values.push(diag);
                    diagonal_pending = false;
                }
                indices.push(b as u32);
                values.push(w);
            }
            if diagonal_pending {
                indices.push(a as u32);
                values.push(diag);
            }
            indptr.push(indices.len());
        }
        let pattern = SparsityPattern::new(n, indptr, indices)?;
        CsrMatrix::new(std::sync::Arc::new(pattern), values)
    }

    /// Connected components over edges of positive weight: a component
    /// label per unknown (labels `0..count`, in order of first unknown).
    pub fn components(&self) -> Vec<u32> {
        let n = self.n();
        let mut label = vec![u32::MAX; n];
        let mut next = 0;
        let mut stack = Vec::new();
        for start in 0..n {
            if label[start] != u32::MAX {
                continue;
            }
            label[start] = next;
            stack.push(start);
            while let Some(a) = stack.pop() {
                for (b, w) in self.edges(a) {
                    if w > 0.0 && label[b] == u32::MAX {
                        label[b] = next;
                        stack.push(b);
                    }
                }
            }
            next += 1;
        }
        label
    }
}
