#include "reference.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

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

}  // namespace meshseq_ref
