//! The spatial region of interest: a sorted vertex set, its local numbering
//! and its boundary (ROI vertices with a neighbour outside the ROI).

use crate::connectivity::Connectivity;
use crate::error::{Error, Result};

/// Marker for "not in the region" in [`Region::local`].
pub(crate) const OUTSIDE: u32 = u32::MAX;

/// A validated region of interest over `V` vertices.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Region {
    /// ROI vertices, strictly increasing.
    pub vertices: Vec<u32>,
    /// `local[i]` = rank of vertex `i` in `vertices`, or [`OUTSIDE`].
    pub local: Vec<u32>,
    /// `boundary[r]`: ROI vertex `vertices[r]` has a neighbour outside.
    pub boundary: Vec<bool>,
}

impl Region {
    /// The region `vertices` (any order, no duplicates; `None`: all).
    pub fn new(conn: &Connectivity, vertices: Option<&[u32]>) -> Result<Region> {
        let n = conn.n_vertices();
        let mut sorted: Vec<u32> = match vertices {
            None => (0..n as u32).collect(),
            Some(v) => v.to_vec(),
        };
        sorted.sort_unstable();
        if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
            return Err(Error::invalid_argument(format!(
                "region of interest lists vertex {} twice",
                w[0]
            )));
        }
        if let Some(&bad) = sorted.last().filter(|&&i| i as usize >= n) {
            return Err(Error::invalid_argument(format!(
                "region of interest vertex {bad} is out of range (V = {n})"
            )));
        }
        if sorted.is_empty() {
            return Err(Error::invalid_argument("region of interest is empty"));
        }
        let mut local = vec![OUTSIDE; n];
        for (r, &i) in sorted.iter().enumerate() {
            local[i as usize] = r as u32;
        }
        let mut boundary = vec![false; sorted.len()];
        for &[i, j] in conn.edges() {
            let (li, lj) = (local[i as usize], local[j as usize]);
            if li != OUTSIDE && lj == OUTSIDE {
                boundary[li as usize] = true;
            }
            if lj != OUTSIDE && li == OUTSIDE {
                boundary[lj as usize] = true;
            }
        }
        Ok(Region {
            vertices: sorted,
            local,
            boundary,
        })
    }

    /// Number of ROI vertices.
    pub fn len(&self) -> usize {
        self.vertices.len()
    }

    /// Whether vertex `i` is in the region.
    pub fn contains(&self, i: usize) -> bool {
        self.local.get(i).is_some_and(|&l| l != OUTSIDE)
    }

    /// ROI edges `(r_i, r_j, e)`: mesh edge `e` with both ends in the region,
    /// in local numbering (edges leaving the region are dropped, SPEC §6).
    pub fn edges(&self, conn: &Connectivity) -> Vec<(u32, u32, usize)> {
        conn.edges()
            .iter()
            .enumerate()
            .filter_map(|(e, &[i, j])| {
                let (li, lj) = (self.local[i as usize], self.local[j as usize]);
                (li != OUTSIDE && lj != OUTSIDE).then_some((li, lj, e))
            })
            .collect()
    }
}
