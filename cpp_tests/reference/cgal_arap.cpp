// The only translation unit with CGAL's Surface_mesh_deformation (the
// heaviest CGAL header of the suite): static ARAP and SR-ARAP as references
// and as a benchmark baseline.
#include "reference.hpp"

#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_deformation.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <unordered_map>

namespace meshseq_ref {

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Halfedge = boost::graph_traits<Mesh>::halfedge_descriptor;

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(a) << 32) | b;
}

// A model of SurfaceMeshDeformationWeights returning given per-edge weights.
struct GivenWeights {
  using Triangle_mesh = Mesh;
  std::shared_ptr<const std::unordered_map<std::uint64_t, double>> weights;
  template <class VertexPointMap>
  double operator()(Halfedge h, const Mesh& mesh, VertexPointMap) const {
    const auto a = static_cast<std::uint32_t>(mesh.source(h).idx());
    const auto b = static_cast<std::uint32_t>(mesh.target(h).idx());
    const auto it = weights->find(edge_key(a, b));
    if (it == weights->end()) throw std::logic_error("no weight for a mesh edge");
    return it->second;
  }
};

Mesh to_surface_mesh(const TriangleMesh& flat) {
  Mesh mesh;
  for (std::size_t i = 0; i < flat.n_vertices(); ++i) {
    mesh.add_vertex(Point(flat.positions[3 * i], flat.positions[3 * i + 1], flat.positions[3 * i + 2]));
  }
  for (std::size_t f = 0; f < flat.n_triangles(); ++f) {
    const auto face = mesh.add_face(Mesh::Vertex_index(flat.triangles[3 * f]),
                                    Mesh::Vertex_index(flat.triangles[3 * f + 1]),
                                    Mesh::Vertex_index(flat.triangles[3 * f + 2]));
    if (face == Mesh::null_face()) throw std::runtime_error("CGAL refused triangle " + std::to_string(f));
  }
  return mesh;
}

// The per-edge weights as a map from the sorted vertex pair.
std::shared_ptr<const std::unordered_map<std::uint64_t, double>> weight_map(
    const std::vector<std::uint32_t>* edges, const std::vector<double>* edge_weights) {
  if (edges == nullptr || edge_weights == nullptr || edges->size() != 2 * edge_weights->size()) {
    throw std::invalid_argument("edge_weights needs the edges, one weight per edge");
  }
  auto map = std::make_shared<std::unordered_map<std::uint64_t, double>>();
  for (std::size_t e = 0; e < edge_weights->size(); ++e) {
    (*map)[edge_key((*edges)[2 * e], (*edges)[2 * e + 1])] = (*edge_weights)[e];
  }
  return map;
}

template <class Deform>
CgalArapResult run(Mesh& mesh, Deform& deform, const std::vector<std::uint32_t>& control,
                   const std::vector<double>& targets, unsigned iterations) {
  using clock = std::chrono::steady_clock;
  deform.insert_roi_vertices(mesh.vertices().begin(), mesh.vertices().end());
  for (const std::uint32_t c : control) deform.insert_control_vertex(Mesh::Vertex_index(c));
  CgalArapResult out;
  const auto t0 = clock::now();
  if (!deform.preprocess()) throw std::runtime_error("CGAL preprocess() failed");
  const auto t1 = clock::now();
  for (std::size_t h = 0; h < control.size(); ++h) {
    deform.set_target_position(Mesh::Vertex_index(control[h]),
                               Point(targets[3 * h], targets[3 * h + 1], targets[3 * h + 2]));
  }
  deform.set_iterations(iterations);
  deform.set_tolerance(0.0);
  deform.deform();
  const auto t2 = clock::now();
  out.preprocess_seconds = std::chrono::duration<double>(t1 - t0).count();
  out.deform_seconds = std::chrono::duration<double>(t2 - t1).count();
  out.positions.reserve(3 * mesh.number_of_vertices());
  for (const auto v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    out.positions.insert(out.positions.end(), {p.x(), p.y(), p.z()});
  }
  return out;
}

}  // namespace

CgalArapResult cgal_arap(const TriangleMesh& flat, const std::vector<std::uint32_t>& control,
                         const std::vector<double>& targets, unsigned iterations,
                         const std::vector<std::uint32_t>* edges,
                         const std::vector<double>* edge_weights) {
  if (targets.size() != 3 * control.size()) throw std::invalid_argument("targets: 3 per control vertex");
  Mesh mesh = to_surface_mesh(flat);
  if (edge_weights == nullptr) {
    CGAL::Surface_mesh_deformation<Mesh, CGAL::Default, CGAL::Default, CGAL::ORIGINAL_ARAP> deform(mesh);
    return run(mesh, deform, control, targets, iterations);
  }
  using Deform = CGAL::Surface_mesh_deformation<Mesh, CGAL::Default, CGAL::Default,
                                                CGAL::ORIGINAL_ARAP, GivenWeights>;
  Deform deform(mesh, get(CGAL::vertex_index, mesh), get(CGAL::halfedge_index, mesh),
                get(CGAL::vertex_point, mesh), GivenWeights{weight_map(edges, edge_weights)});
  return run(mesh, deform, control, targets, iterations);
}

CgalArapResult cgal_sr_arap(const TriangleMesh& flat, const std::vector<std::uint32_t>& control,
                            const std::vector<double>& targets, unsigned iterations, double alpha,
                            const std::vector<std::uint32_t>& edges,
                            const std::vector<double>& edge_weights) {
  if (targets.size() != 3 * control.size()) throw std::invalid_argument("targets: 3 per control vertex");
  Mesh mesh = to_surface_mesh(flat);
  using Deform = CGAL::Surface_mesh_deformation<Mesh, CGAL::Default, CGAL::Default,
                                                CGAL::SRE_ARAP, GivenWeights>;
  Deform deform(mesh, get(CGAL::vertex_index, mesh), get(CGAL::halfedge_index, mesh),
                get(CGAL::vertex_point, mesh), GivenWeights{weight_map(&edges, &edge_weights)});
  deform.set_sre_arap_alpha(alpha);
  return run(mesh, deform, control, targets, iterations);
}

}  // namespace meshseq_ref
