#include "reference.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace meshseq_ref {

namespace {

struct DoubleTraits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
};
using Mesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

TriangleMesh to_flat(const Mesh& mesh) {
  TriangleMesh out;
  out.positions.reserve(3 * mesh.n_vertices());
  for (const auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    out.positions.insert(out.positions.end(), {p[0], p[1], p[2]});
  }
  out.triangles.reserve(3 * mesh.n_faces());
  for (const auto f : mesh.faces()) {
    for (const auto v : mesh.fv_range(f)) {
      out.triangles.push_back(static_cast<std::uint32_t>(v.idx()));
    }
  }
  return out;
}

Mesh from_flat(const TriangleMesh& flat) {
  Mesh mesh;
  for (std::size_t i = 0; i < flat.n_vertices(); ++i) {
    mesh.add_vertex(Mesh::Point(flat.positions[3 * i], flat.positions[3 * i + 1],
                                flat.positions[3 * i + 2]));
  }
  for (std::size_t f = 0; f < flat.n_triangles(); ++f) {
    const auto face = mesh.add_face(Mesh::VertexHandle(static_cast<int>(flat.triangles[3 * f])),
                                    Mesh::VertexHandle(static_cast<int>(flat.triangles[3 * f + 1])),
                                    Mesh::VertexHandle(static_cast<int>(flat.triangles[3 * f + 2])));
    if (!face.is_valid()) {
      throw std::runtime_error("OpenMesh refused triangle " + std::to_string(f));
    }
  }
  return mesh;
}

}  // namespace

TriangleMesh read_obj_openmesh(const std::string& path) {
  Mesh mesh;
  OpenMesh::IO::Options options;  // positions only
  if (!OpenMesh::IO::read_mesh(mesh, path, options)) {
    throw std::runtime_error("OpenMesh cannot read " + path);
  }
  return to_flat(mesh);
}

std::array<long, 2> openmesh_edge_faces(const TriangleMesh& flat, std::uint32_t i,
                                        std::uint32_t j) {
  const Mesh mesh = from_flat(flat);
  const auto he = mesh.find_halfedge(Mesh::VertexHandle(static_cast<int>(i)),
                                     Mesh::VertexHandle(static_cast<int>(j)));
  if (!he.is_valid()) {
    throw std::runtime_error("no edge (" + std::to_string(i) + "," + std::to_string(j) + ")");
  }
  const auto side = [&](Mesh::HalfedgeHandle h) -> long {
    const auto f = mesh.face_handle(h);
    return f.is_valid() ? f.idx() : -1;
  };
  return {side(he), side(mesh.opposite_halfedge_handle(he))};
}

// Hand-written over the half-edges: for each edge, each side with a face
// contributes cot/2 of the angle at the vertex opposite the edge (the
// to-vertex of the next half-edge), cot = (u . v) / |u x v| with u, v the
// vectors from that vertex to the edge's ends and u . v from the law of
// cosines. Areas: a third of |e1 x e2|/2
// of every face to each of its corners.
CotanReference cotan_reference_openmesh(const TriangleMesh& flat) {
  const Mesh mesh = from_flat(flat);
  struct Entry {
    std::uint32_t i, j;
    double w;
  };
  std::vector<Entry> entries;
  entries.reserve(mesh.n_edges());
  for (const auto e : mesh.edges()) {
    double w = 0;
    for (int side = 0; side < 2; ++side) {
      const auto h = mesh.halfedge_handle(e, side);
      if (mesh.is_boundary(h)) continue;
      const Mesh::Point& a = mesh.point(mesh.from_vertex_handle(h));
      const Mesh::Point& b = mesh.point(mesh.to_vertex_handle(h));
      const Mesh::Point& o = mesh.point(mesh.to_vertex_handle(mesh.next_halfedge_handle(h)));
      // Law of cosines for the numerator (not CGAL's dot product):
      // u . v = (|u|^2 + |v|^2 - |a - b|^2) / 2.
      const OpenMesh::Vec3d u = a - o, v = b - o, e = a - b;
      const double dot = 0.5 * (u.sqrnorm() + v.sqrnorm() - e.sqrnorm());
      w += 0.5 * dot / OpenMesh::cross(u, v).norm();
    }
    const auto h0 = mesh.halfedge_handle(e, 0);
    const auto a = static_cast<std::uint32_t>(mesh.from_vertex_handle(h0).idx());
    const auto b = static_cast<std::uint32_t>(mesh.to_vertex_handle(h0).idx());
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
  out.areas.assign(mesh.n_vertices(), 0.0);
  for (const auto f : mesh.faces()) {
    std::array<int, 3> v{};
    int c = 0;
    for (const auto u : mesh.fv_range(f)) v[c++] = u.idx();
    const Mesh::Point& p0 = mesh.point(Mesh::VertexHandle(v[0]));
    const OpenMesh::Vec3d e1 = mesh.point(Mesh::VertexHandle(v[1])) - p0;
    const OpenMesh::Vec3d e2 = mesh.point(Mesh::VertexHandle(v[2])) - p0;
    const double third = OpenMesh::cross(e1, e2).norm() / 6.0;
    for (const int i : v) out.areas[i] += third;
  }
  return out;
}

}  // namespace meshseq_ref
