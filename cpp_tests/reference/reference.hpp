// Reference code for the C/C++ tests: mesh readers (OpenMesh, a minimal
// OBJ reader) and CGAL cross-checks. Independent of meshseq (no cargo); the
// header exposes plain data only, so test TUs stay light.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace meshseq_ref {

// A triangle mesh as flat arrays: positions #V*3 doubles, triangles #F*3
// 0-based indices, both in the order of the file.
struct TriangleMesh {
  std::vector<double> positions;
  std::vector<std::uint32_t> triangles;
  std::size_t n_vertices() const { return positions.size() / 3; }
  std::size_t n_triangles() const { return triangles.size() / 3; }
};

// Minimal OBJ reader: `v x y z` and `f a b c` lines (1-based or negative
// indices, `a/b/c` forms keep the position index); vertices in file order,
// never merged. Throws std::runtime_error naming file and line.
TriangleMesh read_obj_plain(const std::string& path);

// Reads with OpenMesh (TriMesh with double points); vertex and face order
// are those OpenMesh gives (checked against read_obj_plain by the tests).
// Throws std::runtime_error when OpenMesh fails.
TriangleMesh read_obj_openmesh(const std::string& path);

// The two triangles of edge (i, j) of an OpenMesh mesh built from `mesh`
// in order (add_vertex/add_face); -1 for a missing side. Throws if the edge
// does not exist.
std::array<long, 2> openmesh_edge_faces(const TriangleMesh& mesh, std::uint32_t i,
                                        std::uint32_t j);

// What CGAL's Surface_mesh says about a mesh built vertex by vertex and
// face by face in order.
struct CgalSummary {
  std::size_t n_vertices = 0;
  std::size_t n_faces = 0;
  std::size_t n_edges = 0;
  std::size_t n_border_edges = 0;
  bool closed = false;
  bool valid = false;
  std::array<double, 3> bbox_min{};
  std::array<double, 3> bbox_max{};
};
CgalSummary cgal_summary(const TriangleMesh& mesh);

}  // namespace meshseq_ref

namespace meshseq_ref {

// The per-frame cotangent Laplacian of one mesh, as plain arrays: the
// stiffness weights C_ij = (cot a + cot b)/2 of the angles opposite edge
// (i, j) (one term on a boundary edge) and the barycentric vertex areas
// A_i (a third of each incident triangle's area). Edges are the sorted
// unique (i < j) pairs, the order of meshseq_sequence_edges().
struct CotanReference {
  std::vector<std::uint32_t> edges;  // #E*2
  std::vector<double> weights;       // #E, C_ij
  std::vector<double> areas;         // #V, A_i
};

// With CGAL: Surface_mesh, CGAL::Weights::cotangent_weight per edge and
// CGAL::Weights::barycentric_area per corner (cgal_reference.cpp).
CotanReference cotan_reference_cgal(const TriangleMesh& mesh);

// Written by hand over OpenMesh half-edges (openmesh_io.cpp).
CotanReference cotan_reference_openmesh(const TriangleMesh& mesh);

// CGAL::Weights::cotangent_weight(t, r, p, q) for edge (q, r) with opposite
// vertices t and p, as CGAL returns it (for the convention check).
double cgal_cotangent_weight(const std::array<double, 3>& t, const std::array<double, 3>& r,
                             const std::array<double, 3>& p, const std::array<double, 3>& q);

}  // namespace meshseq_ref

namespace meshseq_ref {

// Static ARAP on one mesh with CGAL's Surface_mesh_deformation
// (ORIGINAL_ARAP, default solver Eigen SparseLU), ROI = all vertices, the
// `control` vertices held (hard constraints) at `targets` (#control*3),
// exactly `iterations` iterations (set_tolerance(0)). With `edge_weights`
// (#E, one per sorted edge of `edges`, #E*2) CGAL uses those weights for
// both half-edges of an edge instead of its own (which clamp each cotangent
// separately: max(cot a, 0)/2 + max(cot b, 0)/2). cgal_arap.cpp: the only
// translation unit with Surface_mesh_deformation.
struct CgalArapResult {
  std::vector<double> positions;  // #V*3
  double preprocess_seconds = 0;  // ROI, weights, factorisation (preprocess())
  double deform_seconds = 0;      // deform(): `iterations` iterations
};
CgalArapResult cgal_arap(const TriangleMesh& mesh, const std::vector<std::uint32_t>& control,
                         const std::vector<double>& targets, unsigned iterations,
                         const std::vector<std::uint32_t>* edges = nullptr,
                         const std::vector<double>* edge_weights = nullptr);

// As cgal_arap() with SRE_ARAP (SR-ARAP, rotation-smoothness weight `alpha`
// via set_sre_arap_alpha) and the given per-edge weights. CGAL's local step
// visits the vertices in order and reads the rotations already updated in
// the same sweep (Gauss-Seidel).
CgalArapResult cgal_sr_arap(const TriangleMesh& mesh, const std::vector<std::uint32_t>& control,
                            const std::vector<double>& targets, unsigned iterations, double alpha,
                            const std::vector<std::uint32_t>& edges,
                            const std::vector<double>& edge_weights);

}  // namespace meshseq_ref
