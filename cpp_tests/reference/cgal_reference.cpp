// CGAL cross-checks without Surface_mesh_deformation: the mesh summary and
// the reference cotangent Laplacian (CGAL headers are heavy to compile, so
// these share one translation unit; the deformation has its own).
#include "reference.hpp"

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Weights/barycentric_region_weights.h>
#include <CGAL/Weights/cotangent_weights.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace meshseq_ref {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

// Vertex i of `flat` is vertex index i of the mesh (added in order).
Mesh to_surface_mesh(const TriangleMesh& flat) {
  Mesh mesh;
  std::vector<Mesh::Vertex_index> vertices;
  vertices.reserve(flat.n_vertices());
  for (std::size_t i = 0; i < flat.n_vertices(); ++i) {
    vertices.push_back(mesh.add_vertex(
        Point(flat.positions[3 * i], flat.positions[3 * i + 1], flat.positions[3 * i + 2])));
  }
  for (std::size_t f = 0; f < flat.n_triangles(); ++f) {
    const auto face = mesh.add_face(vertices[flat.triangles[3 * f]],
                                    vertices[flat.triangles[3 * f + 1]],
                                    vertices[flat.triangles[3 * f + 2]]);
    if (face == Mesh::null_face()) {
      throw std::runtime_error("CGAL refused triangle " + std::to_string(f));
    }
  }
  return mesh;
}

Point point(const std::array<double, 3>& p) { return Point(p[0], p[1], p[2]); }

}  // namespace

double cgal_cotangent_weight(const std::array<double, 3>& t, const std::array<double, 3>& r,
                             const std::array<double, 3>& p, const std::array<double, 3>& q) {
  return CGAL::Weights::cotangent_weight(point(t), point(r), point(p), point(q));
}

// Convention (CGAL 5.5, checked numerically by Reference.CgalCotangentWeightConvention):
// cotangent_weight(t, r, p, q) for the edge (q, r) with opposite vertices t
// and p returns 2 (cot t + cot p), so C_ij = (cot t + cot p)/2 is a quarter
// of it. A boundary edge has one opposite vertex t: cotangent_weight(t, r,
// t, q) = 4 cot t, and its C_ij = cot t / 2 is an eighth of it.
CotanReference cotan_reference_cgal(const TriangleMesh& flat) {
  const Mesh mesh = to_surface_mesh(flat);
  struct Entry {
    std::uint32_t i, j;
    double w;
  };
  std::vector<Entry> entries;
  entries.reserve(mesh.number_of_edges());
  for (const auto e : mesh.edges()) {
    const auto h = mesh.halfedge(e);
    const auto o = mesh.opposite(h);
    const auto q = mesh.source(h), r = mesh.target(h);
    double w = 0;
    if (!mesh.is_border(h) && !mesh.is_border(o)) {
      const auto t = mesh.target(mesh.next(h)), p = mesh.target(mesh.next(o));
      w = CGAL::Weights::cotangent_weight(mesh.point(t), mesh.point(r), mesh.point(p),
                                          mesh.point(q)) / 4.0;
    } else {
      const auto inner = mesh.is_border(h) ? o : h;
      const auto t = mesh.target(mesh.next(inner));
      w = CGAL::Weights::cotangent_weight(mesh.point(t), mesh.point(r), mesh.point(t),
                                          mesh.point(q)) / 8.0;
    }
    const std::uint32_t a = static_cast<std::uint32_t>(q.idx()), b = static_cast<std::uint32_t>(r.idx());
    entries.push_back({std::min(a, b), std::max(a, b), w});
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& x, const Entry& y) {
    return x.i != y.i ? x.i < y.i : x.j < y.j;
  });
  CotanReference out;
  for (const Entry& x : entries) {
    out.edges.push_back(x.i);
    out.edges.push_back(x.j);
    out.weights.push_back(x.w);
  }
  // barycentric_area(p, q, r): the area of the barycentric region of q in
  // the triangle (p, q, r), built from midpoints and the centroid.
  out.areas.assign(flat.n_vertices(), 0.0);
  for (const auto f : mesh.faces()) {
    std::array<Mesh::Vertex_index, 3> v;
    int c = 0;
    for (const auto u : mesh.vertices_around_face(mesh.halfedge(f))) v[c++] = u;
    for (int k = 0; k < 3; ++k) {
      out.areas[v[k].idx()] += CGAL::Weights::barycentric_area(
          mesh.point(v[(k + 2) % 3]), mesh.point(v[k]), mesh.point(v[(k + 1) % 3]));
    }
  }
  return out;
}

CgalSummary cgal_summary(const TriangleMesh& flat) {
  const Mesh mesh = to_surface_mesh(flat);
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
