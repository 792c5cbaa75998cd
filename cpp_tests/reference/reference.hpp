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
