// The only CGAL translation unit (CGAL headers are heavy to compile).
#include "reference.hpp"

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <stdexcept>

namespace meshseq_ref {

CgalSummary cgal_summary(const TriangleMesh& flat) {
  using Kernel = CGAL::Simple_cartesian<double>;
  using Mesh = CGAL::Surface_mesh<Kernel::Point_3>;
  Mesh mesh;
  std::vector<Mesh::Vertex_index> vertices;
  vertices.reserve(flat.n_vertices());
  for (std::size_t i = 0; i < flat.n_vertices(); ++i) {
    vertices.push_back(mesh.add_vertex(Kernel::Point_3(
        flat.positions[3 * i], flat.positions[3 * i + 1], flat.positions[3 * i + 2])));
  }
  for (std::size_t f = 0; f < flat.n_triangles(); ++f) {
    const auto face = mesh.add_face(vertices[flat.triangles[3 * f]],
                                    vertices[flat.triangles[3 * f + 1]],
                                    vertices[flat.triangles[3 * f + 2]]);
    if (face == Mesh::null_face()) {
      throw std::runtime_error("CGAL refused triangle " + std::to_string(f));
    }
  }
  CgalSummary s;
  s.n_vertices = mesh.number_of_vertices();
  s.n_faces = mesh.number_of_faces();
  s.n_edges = mesh.number_of_edges();
  for (const auto e : mesh.edges()) {
    if (mesh.is_border(e)) {
      ++s.n_border_edges;
    }
  }
  s.closed = CGAL::is_closed(mesh);
  s.valid = mesh.is_valid(false);
  CGAL::Bbox_3 box;
  for (const auto v : mesh.vertices()) {
    box += mesh.point(v).bbox();
  }
  s.bbox_min = {box.xmin(), box.ymin(), box.zmin()};
  s.bbox_max = {box.xmax(), box.ymax(), box.zmax()};
  return s;
}

}  // namespace meshseq_ref
