//! The shared connectivity of a mesh sequence: triangles, unique edges and the
//! incidences the operator needs, validated once (SPEC §1).

use crate::error::{Error, ErrorKind, Result};

/// Marker for "no triangle" in [`Connectivity::edge_triangles`].
pub const NO_TRIANGLE: u32 = u32::MAX;

/// Validated triangle connectivity shared by every frame.
///
/// Shapes: `triangles` is `F x 3`, `edges` is `E x 2` with `i < j`, sorted
/// lexicographically; `edge_triangles` is `E x 2` (second entry
/// [`NO_TRIANGLE`] on a boundary edge); `triangle_edges[f][c]` is the edge
/// opposite corner `c` of triangle `f`.
#[derive(Debug, Clone, PartialEq)]
pub struct Connectivity {
    n_vertices: usize,
    triangles: Vec<[u32; 3]>,
    edges: Vec<[u32; 2]>,
    edge_triangles: Vec<[u32; 2]>,
    triangle_edges: Vec<[u32; 3]>,
    vertex_triangle_offsets: Vec<usize>,
    vertex_triangles: Vec<u32>,
}

impl Connectivity {
    /// Validates `triangles` over `n_vertices` vertices: indices in range, no
    /// repeated index, no duplicate triangle, at most two triangles per edge, no
    /// isolated vertex. The first violation found is returned, naming it.
    pub fn new(n_vertices: usize, triangles: Vec<[u32; 3]>) -> Result<Self> {
        if n_vertices == 0 {
            return Err(Error::invalid_argument(
                "V=0: a sequence needs at least 3 vertices",
            ));
        }
        if n_vertices > u32::MAX as usize {
            return Err(Error::new(
                ErrorKind::SizeOverflow,
                format!("V={n_vertices} does not fit 32-bit vertex indices"),
            ));
        }
        if triangles.is_empty() {
            return Err(Error::invalid_argument(
                "F=0: a sequence needs at least one triangle",
            ));
        }
        if triangles.len() > (u32::MAX / 3) as usize {
            return Err(Error::new(
                ErrorKind::SizeOverflow,
                format!("F={} does not fit 32-bit indices", triangles.len()),
            ));
        }
        check_indices(n_vertices, &triangles)?;
        check_duplicates(&triangles)?;
        let (edges, edge_triangles, triangle_edges) = build_edges(&triangles)?;
        let (vertex_triangle_offsets, vertex_triangles) = vertex_triangles(n_vertices, &triangles)?;
        Ok(Connectivity {
            n_vertices,
            triangles,
            edges,
            edge_triangles,
            triangle_edges,
            vertex_triangle_offsets,
            vertex_triangles,
        })
    }

    /// Number of vertices `V`.
    pub fn n_vertices(&self) -> usize {
        self.n_vertices
    }

    /// Number of triangles `F`.
    pub fn n_triangles(&self) -> usize {
        self.triangles.len()
    }

    /// Number of unique edges `E`.
    pub fn n_edges(&self) -> usize {
        self.edges.len()
    }

    /// The triangles, `F x 3` vertex indices.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The unique edges, `E x 2`, each `(i, j)` with `i < j`, sorted.
    pub fn edges(&self) -> &[[u32; 2]] {
        &self.edges
    }

    /// For each edge, its one or two triangles (`NO_TRIANGLE` for a missing second).
    pub fn edge_triangles(&self) -> &[[u32; 2]] {
        &self.edge_triangles
    }

    /// For each triangle, the edge index opposite each of its corners.
    pub fn triangle_edges(&self) -> &[[u32; 3]] {
        &self.triangle_edges
    }

    /// The triangles incident to vertex `i`, in increasing order.
    pub fn triangles_of_vertex(&self, i: usize) -> &[u32] {
        let range = self.vertex_triangle_offsets[i]..self.vertex_triangle_offsets[i + 1];
        &self.vertex_triangles[range]
    }

    /// Index of edge `(i, j)` (either order), if it exists.
    pub fn edge_index(&self, i: u32, j: u32) -> Option<usize> {
        let key = [i.min(j), i.max(j)];
        self.edges.binary_search(&key).ok()
    }

    /// Number of boundary edges (edges with one triangle).
    pub fn n_boundary_edges(&self) -> usize {
        self.edge_triangles
            .iter()
            .filter(|t| t[1] == NO_TRIANGLE)
            .count()
    }
}

fn check_indices(n_vertices: usize, triangles: &[[u32; 3]]) -> Result<()> {
    for (f, t) in triangles.iter().enumerate() {
        for (c, &v) in t.iter().enumerate() {
            if v as usize >= n_vertices {
                return Err(Error::new(
                    ErrorKind::IndexOutOfRange,
                    format!("triangle {f} corner {c} has vertex index {v}, but V={n_vertices}"),
                ));
            }
        }
        if t[0] == t[1] || t[0] == t[2] {
            return Err(repeated(f, t[0]));
        }
        if t[1] == t[2] {
            return Err(repeated(f, t[1]));
        }
    }
    Ok(())
}

fn repeated(f: usize, v: u32) -> Error {
    Error::new(
        ErrorKind::RepeatedVertex,
        format!("triangle {f} repeats vertex {v}"),
    )
}

fn check_duplicates(triangles: &[[u32; 3]]) -> Result<()> {
    let mut keyed: Vec<([u32; 3], u32)> = Vec::new();
    keyed.try_reserve_exact(triangles.len())?;
    keyed.extend(triangles.iter().enumerate().map(|(f, t)| {
        let mut s = *t;
        s.sort_unstable();
        (s, f as u32)
    }));
    keyed.sort_unstable();
    for pair in keyed.windows(2) {
        if pair[0].0 == pair[1].0 {
            let [a, b, c] = pair[0].0;
            return Err(Error::new(
                ErrorKind::DuplicateTriangle,
                format!(
                    "triangles {} and {} are duplicates (vertices {a}, {b}, {c})",
                    pair[0].1, pair[1].1
                ),
            ));
        }
    }
    Ok(())
}

type EdgeTables = (Vec<[u32; 2]>, Vec<[u32; 2]>, Vec<[u32; 3]>);

fn build_edges(triangles: &[[u32; 3]]) -> Result<EdgeTables> {
    // (edge key, triangle, corner opposite the edge), sorted so equal edges are adjacent.
    let mut half: Vec<([u32; 2], u32, u8)> = Vec::new();
    half.try_reserve_exact(3 * triangles.len())?;
    for (f, t) in triangles.iter().enumerate() {
        for c in 0..3 {
            let (a, b) = (t[(c + 1) % 3], t[(c + 2) % 3]);
            half.push(([a.min(b), a.max(b)], f as u32, c as u8));
        }
    }
    half.sort_unstable();
    let mut edges = Vec::new();
    let mut edge_triangles = Vec::new();
    let mut triangle_edges = vec![[0u32; 3]; triangles.len()];
    let mut start = 0;
    while start < half.len() {
        let key = half[start].0;
        let mut end = start + 1;
        while end < half.len() && half[end].0 == key {
            end += 1;
        }
        if end - start > 2 {
            let list: Vec<String> = half[start..end].iter().map(|h| h.1.to_string()).collect();
            return Err(Error::new(
                ErrorKind::NonManifoldEdge,
                format!(
                    "edge ({},{}) has {} triangles ({})",
                    key[0],
                    key[1],
                    end - start,
                    list.join(", ")
                ),
            ));
        }
        let e = edges.len() as u32;
        let second = if end - start == 2 {
            half[start + 1].1
        } else {
            NO_TRIANGLE
        };
        edges.push(key);
        edge_triangles.push([half[start].1, second]);
        for h in &half[start..end] {
            triangle_edges[h.1 as usize][h.2 as usize] = e;
        }
        start = end;
    }
    Ok((edges, edge_triangles, triangle_edges))
}

fn vertex_triangles(n_vertices: usize, triangles: &[[u32; 3]]) -> Result<(Vec<usize>, Vec<u32>)> {
    let mut offsets = crate::error::try_vec(n_vertices + 1, 0usize)?;
    for t in triangles {
        for &v in t {
            offsets[v as usize + 1] += 1;
        }
    }
    if let Some(i) = (0..n_vertices).find(|&i| offsets[i + 1] == 0) {
        return Err(Error::new(
            ErrorKind::IsolatedVertex,
            format!("vertex {i} belongs to no triangle"),
        ));
    }
    for i in 0..n_vertices {
        offsets[i + 1] += offsets[i];
    }
    let mut fill = offsets.clone();
    let mut list = crate::error::try_vec(offsets[n_vertices], 0u32)?;
    for (f, t) in triangles.iter().enumerate() {
        for &v in t {
            list[fill[v as usize]] = f as u32;
            fill[v as usize] += 1;
        }
    }
    Ok((offsets, list))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> Vec<[u32; 3]> {
        vec![[0, 1, 2], [0, 3, 1], [1, 3, 2], [0, 2, 3]]
    }

    #[test]
    fn tetrahedron_has_six_interior_edges() {
        let c = Connectivity::new(4, tetra()).unwrap();
        assert_eq!(c.n_edges(), 6);
        assert_eq!(c.n_boundary_edges(), 0);
        assert_eq!(c.edges()[0], [0, 1]);
        for (f, t) in c.triangles().iter().enumerate() {
            for k in 0..3 {
                let e = c.edges()[c.triangle_edges()[f][k] as usize];
                let mut want = [t[(k + 1) % 3], t[(k + 2) % 3]];
                want.sort();
                assert_eq!(e, want);
            }
        }
        assert_eq!(c.triangles_of_vertex(3), &[1, 2, 3]);
    }

    #[test]
    fn violations_are_named() {
        let e = Connectivity::new(3, vec![[0, 1, 3]]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::IndexOutOfRange);
        assert!(e.message().contains("triangle 0"), "{e}");
        let e = Connectivity::new(3, vec![[0, 1, 2], [2, 2, 1]]).unwrap_err();
        assert_eq!(e.message(), "triangle 1 repeats vertex 2");
        let e = Connectivity::new(3, vec![[0, 1, 2], [2, 1, 0]]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::DuplicateTriangle);
        let e = Connectivity::new(5, vec![[0, 1, 2], [0, 1, 3], [1, 0, 4]]).unwrap_err();
        assert_eq!(e.kind(), ErrorKind::NonManifoldEdge);
        assert!(e.message().starts_with("edge (0,1) has 3 triangles"), "{e}");
        let e = Connectivity::new(4, vec![[0, 1, 2]]).unwrap_err();
        assert_eq!(e.message(), "vertex 3 belongs to no triangle");
    }
}
