// elastic-cow through OpenMesh (and a plain reader, and CGAL) into the C API.
#include "reference/reference.hpp"
#include "test_support.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <utility>
#include <vector>

using meshseq_ref::TriangleMesh;
using meshseq_test::last_error;
using meshseq_test::Sequence;

namespace {

constexpr std::size_t kCowV = 2904;
constexpr std::size_t kCowF = 5804;
constexpr std::size_t kCowK = 24;

struct Frames {
  std::vector<std::uint32_t> triangles;
  std::vector<double> positions;  // frame-major, K*V*3
  std::size_t n_vertices = 0;
  std::size_t n_frames = 0;
};

// All frames of elastic-cow read with OpenMesh; every frame must give the
// same face list (and V, F) as frame 0.
Frames read_cow_with_openmesh(const std::string& data) {
  Frames out;
  for (std::size_t k = 0; k < kCowK; ++k) {
    const TriangleMesh m =
        meshseq_ref::read_obj_openmesh(meshseq_test::frame_path(data + "/elastic-cow", int(k)));
    if (k == 0) {
      out.triangles = m.triangles;
      out.n_vertices = m.n_vertices();
    } else {
      EXPECT_EQ(m.n_vertices(), out.n_vertices) << "frame " << k;
      EXPECT_EQ(m.triangles, out.triangles) << "frame " << k;
    }
    out.positions.insert(out.positions.end(), m.positions.begin(), m.positions.end());
  }
  out.n_frames = kCowK;
  return out;
}

std::pair<std::array<double, 3>, std::array<double, 3>> bbox(const std::vector<double>& p) {
  std::array<double, 3> lo, hi;
  lo.fill(std::numeric_limits<double>::infinity());
  hi.fill(-std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < p.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], p[i]);
    hi[i % 3] = std::max(hi[i % 3], p[i]);
  }
  return {lo, hi};
}

// The edges a triangle list implies: sorted unique (i<j) pairs.
std::vector<std::uint32_t> expected_edges(const std::vector<std::uint32_t>& tris) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> set;
  for (std::size_t f = 0; f < tris.size() / 3; ++f) {
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t a = tris[3 * f + c], b = tris[3 * f + (c + 1) % 3];
      set.insert({std::min(a, b), std::max(a, b)});
    }
  }
  std::vector<std::uint32_t> flat;
  for (const auto& e : set) {
    flat.push_back(e.first);
    flat.push_back(e.second);
  }
  return flat;
}

}  // namespace

// OpenMesh keeps the file's vertex order and does not merge vertices (the
// cow has two vertices at the same position, 2210 and 2586 1-based).
TEST(RealData, OpenMeshReaderKeepsFileOrder) {
  MESHSEQ_REQUIRE_DATA(data);
  const std::string path = meshseq_test::frame_path(data + "/elastic-cow", 0);
  const TriangleMesh om = meshseq_ref::read_obj_openmesh(path);
  const TriangleMesh plain = meshseq_ref::read_obj_plain(path);
  ASSERT_EQ(plain.n_vertices(), kCowV);
  ASSERT_EQ(plain.n_triangles(), kCowF);
  ASSERT_EQ(om.n_vertices(), kCowV) << "OpenMesh merged or dropped vertices";
  ASSERT_EQ(om.n_triangles(), kCowF) << "OpenMesh dropped faces";
  EXPECT_EQ(om.triangles, plain.triangles) << "OpenMesh reordered faces or corners";
  // OpenMesh 9.0's OBJ reader parses coordinates as float even into a mesh
  // with double points (every coordinate of this file differs from the
  // correctly rounded double, by up to 6e-8): agreement to float precision.
  double worst = 0;
  for (std::size_t i = 0; i < plain.positions.size(); ++i) {
    worst = std::max(worst, std::abs(om.positions[i] - plain.positions[i]) /
                                std::max(1.0, std::abs(plain.positions[i])));
  }
  EXPECT_LT(worst, 1e-6);
  // The self-touching pair is still two vertices at one position.
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(om.positions[3 * 2209 + c], om.positions[3 * 2585 + c]);
  }
}

TEST(RealData, CowSequenceFromOpenMeshF64) {
  MESHSEQ_REQUIRE_DATA(data);
  const Frames cow = read_cow_with_openmesh(data);
  ASSERT_EQ(cow.n_vertices, kCowV);
  ASSERT_EQ(cow.triangles.size(), 3 * kCowF);

  const std::vector<std::uint32_t> tris_copy = cow.triangles;
  const std::vector<double> pos_copy = cow.positions;
  meshseq_sequence* raw = nullptr;
  ASSERT_EQ(meshseq_sequence_new_f64(kCowV, kCowF, kCowK, cow.triangles.data(),
                                     cow.positions.data(), nullptr, nullptr, &raw),
            MESHSEQ_OK)
      << last_error();
  Sequence seq(raw);
  ASSERT_NE(raw, nullptr);
  EXPECT_EQ(cow.triangles, tris_copy);
  EXPECT_EQ(0, std::memcmp(cow.positions.data(), pos_copy.data(), pos_copy.size() * sizeof(double)));

  std::size_t v = 0, f = 0, k = 0, e = 0;
  ASSERT_EQ(meshseq_sequence_counts(seq.get(), &v, &f, &k, &e), MESHSEQ_OK);
  EXPECT_EQ(v, kCowV);
  EXPECT_EQ(f, kCowF);
  EXPECT_EQ(k, kCowK);
  EXPECT_EQ(e, 3 * kCowF / 2) << "closed mesh: E = 3F/2";

  // Counts with NULL out-pointers skip those counts.
  std::size_t only_e = 0;
  ASSERT_EQ(meshseq_sequence_counts(seq.get(), nullptr, nullptr, nullptr, &only_e), MESHSEQ_OK);
  EXPECT_EQ(only_e, e);

  std::vector<std::uint32_t> tris(3 * kCowF);
  ASSERT_EQ(meshseq_sequence_triangles(seq.get(), tris.data(), tris.size()), MESHSEQ_OK);
  EXPECT_EQ(tris, cow.triangles);

  for (std::size_t frame = 0; frame < kCowK; ++frame) {
    std::vector<double> p(3 * kCowV, -1.0);
    ASSERT_EQ(meshseq_sequence_frame_positions_f64(seq.get(), frame, p.data(), p.size()),
              MESHSEQ_OK);
    EXPECT_EQ(0, std::memcmp(p.data(), &cow.positions[frame * 3 * kCowV], p.size() * sizeof(double)))
        << "frame " << frame;
    std::vector<float> pf(3 * kCowV);
    ASSERT_EQ(meshseq_sequence_frame_positions_f32(seq.get(), frame, pf.data(), pf.size()),
              MESHSEQ_OK);
    for (std::size_t i = 0; i < pf.size(); ++i) {
      ASSERT_EQ(pf[i], static_cast<float>(cow.positions[frame * 3 * kCowV + i])) << i;
    }
  }
  // A frame index out of range is an invalid argument naming it.
  std::vector<double> p(3 * kCowV);
  EXPECT_EQ(meshseq_sequence_frame_positions_f64(seq.get(), kCowK, p.data(), p.size()),
            MESHSEQ_ERR_INVALID_ARGUMENT);
  EXPECT_NE(last_error().find("frame 24"), std::string::npos) << last_error();

  std::vector<double> times(kCowK);
  ASSERT_EQ(meshseq_sequence_times(seq.get(), times.data(), times.size()), MESHSEQ_OK);
  for (std::size_t i = 0; i < kCowK; ++i) {
    EXPECT_EQ(times[i], double(i));
  }

  const auto [lo, hi] = bbox(cow.positions);
  double got_lo[3], got_hi[3];
  ASSERT_EQ(meshseq_sequence_bounding_box(seq.get(), got_lo, got_hi), MESHSEQ_OK);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(got_lo[c], lo[c]) << "axis " << c;
    EXPECT_EQ(got_hi[c], hi[c]) << "axis " << c;
  }

  std::vector<std::uint32_t> edges(2 * e);
  ASSERT_EQ(meshseq_sequence_edges(seq.get(), edges.data(), edges.size()), MESHSEQ_OK);
  for (std::size_t i = 0; i < e; ++i) {
    ASSERT_LT(edges[2 * i], edges[2 * i + 1]) << "edge " << i;
    if (i > 0) {
      const auto prev = std::make_pair(edges[2 * i - 2], edges[2 * i - 1]);
      ASSERT_LT(prev, std::make_pair(edges[2 * i], edges[2 * i + 1])) << "edge " << i;
    }
  }
  EXPECT_EQ(edges, expected_edges(cow.triangles));

  std::size_t zero = 99, collapsing = 99;
  ASSERT_EQ(meshseq_sequence_degenerate_counts(seq.get(), &zero, &collapsing), MESHSEQ_OK);
  EXPECT_EQ(zero, 0u);
  EXPECT_EQ(collapsing, 0u);
}

TEST(RealData, CowSequenceFromOpenMeshF32WithTimes) {
  MESHSEQ_REQUIRE_DATA(data);
  const Frames cow = read_cow_with_openmesh(data);
  const std::vector<float> pos(cow.positions.begin(), cow.positions.end());
  std::vector<double> times(kCowK);
  for (std::size_t k = 0; k < kCowK; ++k) {
    times[k] = 0.25 * double(k) * double(k) + 0.5;  // uneven, increasing
  }
  meshseq_sequence* raw = nullptr;
  ASSERT_EQ(meshseq_sequence_new_f32(kCowV, kCowF, kCowK, cow.triangles.data(), pos.data(),
                                     times.data(), nullptr, &raw),
            MESHSEQ_OK)
      << last_error();
  Sequence seq(raw);
  std::size_t v = 0, f = 0, k = 0, e = 0;
  ASSERT_EQ(meshseq_sequence_counts(seq.get(), &v, &f, &k, &e), MESHSEQ_OK);
  EXPECT_EQ(v, kCowV);
  EXPECT_EQ(f, kCowF);
  EXPECT_EQ(k, kCowK);
  EXPECT_EQ(e, 3 * kCowF / 2);
  for (std::size_t frame = 0; frame < kCowK; frame += 7) {
    std::vector<float> pf(3 * kCowV);
    std::vector<double> pd(3 * kCowV);
    ASSERT_EQ(meshseq_sequence_frame_positions_f32(seq.get(), frame, pf.data(), pf.size()), MESHSEQ_OK);
    ASSERT_EQ(meshseq_sequence_frame_positions_f64(seq.get(), frame, pd.data(), pd.size()), MESHSEQ_OK);
    for (std::size_t i = 0; i < pf.size(); ++i) {
      ASSERT_EQ(pf[i], pos[frame * 3 * kCowV + i]) << "frame " << frame << " coord " << i;
      ASSERT_EQ(pd[i], double(pos[frame * 3 * kCowV + i])) << "frame " << frame << " coord " << i;
    }
  }
  std::vector<double> got(kCowK);
  ASSERT_EQ(meshseq_sequence_times(seq.get(), got.data(), got.size()), MESHSEQ_OK);
  EXPECT_EQ(got, times);
}

// The library's own OBJ folder reader agrees with the plain reader (exactly:
// both round decimal text correctly) and with CGAL's view of the mesh.
TEST(RealData, ReadObjDirAgreesWithReferenceReadersAndCgal) {
  MESHSEQ_REQUIRE_DATA(data);
  const std::string dir = data + "/elastic-cow";
  meshseq_sequence* raw = nullptr;
  ASSERT_EQ(meshseq_sequence_read_obj_dir(dir.c_str(), nullptr, nullptr, &raw), MESHSEQ_OK)
      << last_error();
  Sequence seq(raw);
  std::size_t v = 0, f = 0, k = 0, e = 0;
  ASSERT_EQ(meshseq_sequence_counts(seq.get(), &v, &f, &k, &e), MESHSEQ_OK);
  ASSERT_EQ(v, kCowV);
  ASSERT_EQ(f, kCowF);
  ASSERT_EQ(k, kCowK);

  std::vector<std::uint32_t> tris(3 * f);
  ASSERT_EQ(meshseq_sequence_triangles(seq.get(), tris.data(), tris.size()), MESHSEQ_OK);
  std::array<double, 3> lo{}, hi{};
  for (std::size_t frame = 0; frame < k; ++frame) {
    const TriangleMesh plain =
        meshseq_ref::read_obj_plain(meshseq_test::frame_path(dir, int(frame)));
    ASSERT_EQ(plain.triangles, tris) << "frame " << frame;
    std::vector<double> p(3 * v);
    ASSERT_EQ(meshseq_sequence_frame_positions_f64(seq.get(), frame, p.data(), p.size()), MESHSEQ_OK);
    ASSERT_EQ(p, plain.positions) << "frame " << frame;

    const meshseq_ref::CgalSummary cgal = meshseq_ref::cgal_summary(plain);
    ASSERT_TRUE(cgal.valid);
    EXPECT_TRUE(cgal.closed);
    EXPECT_EQ(cgal.n_vertices, v);
    EXPECT_EQ(cgal.n_faces, f);
    EXPECT_EQ(cgal.n_edges, e);
    EXPECT_EQ(cgal.n_border_edges, 0u);
    EXPECT_EQ(long(cgal.n_vertices) - long(cgal.n_edges) + long(cgal.n_faces), 2) << "genus 0";
    for (int c = 0; c < 3; ++c) {
      lo[c] = frame == 0 ? cgal.bbox_min[c] : std::min(lo[c], cgal.bbox_min[c]);
      hi[c] = frame == 0 ? cgal.bbox_max[c] : std::max(hi[c], cgal.bbox_max[c]);
    }
  }
  double got_lo[3], got_hi[3];
  ASSERT_EQ(meshseq_sequence_bounding_box(seq.get(), got_lo, got_hi), MESHSEQ_OK);
  for (int c = 0; c < 3; ++c) {
    EXPECT_EQ(got_lo[c], lo[c]) << "axis " << c;
    EXPECT_EQ(got_hi[c], hi[c]) << "axis " << c;
  }
}

// A non-manifold edge added to the real mesh: the message names the edge and
// the three triangles (the two OpenMesh finds on that edge, and the new one).
TEST(RealData, NonManifoldEdgeOnTheCowIsNamed) {
  MESHSEQ_REQUIRE_DATA(data);
  TriangleMesh cow =
      meshseq_ref::read_obj_openmesh(meshseq_test::frame_path(data + "/elastic-cow", 0));
  ASSERT_EQ(cow.n_vertices(), kCowV);
  const std::uint32_t a = cow.triangles[3 * 1000], b = cow.triangles[3 * 1000 + 1];
  const auto faces = meshseq_ref::openmesh_edge_faces(cow, a, b);
  ASSERT_GE(faces[0], 0);
  ASSERT_GE(faces[1], 0);
  // A third triangle on edge (a, b) with a vertex far from both.
  std::uint32_t far = 0;
  double best = -1;
  for (std::uint32_t i = 0; i < kCowV; ++i) {
    double d = 0;
    for (int c = 0; c < 3; ++c) {
      const double t = cow.positions[3 * i + c] - cow.positions[3 * a + c];
      d += t * t;
    }
    if (d > best) {
      best = d;
      far = i;
    }
  }
  cow.triangles.insert(cow.triangles.end(), {a, b, far});
  std::vector<double> pos = cow.positions;
  for (double& x : cow.positions) {
    pos.push_back(x + 0.01);
  }
  const std::vector<double> pos_copy = pos;
  const std::vector<std::uint32_t> tris_copy = cow.triangles;
  auto* const sentinel = reinterpret_cast<meshseq_sequence*>(std::uintptr_t{0x5e9});
  meshseq_sequence* out = sentinel;
  EXPECT_EQ(meshseq_sequence_new_f64(kCowV, kCowF + 1, 2, cow.triangles.data(), pos.data(),
                                     nullptr, nullptr, &out),
            MESHSEQ_ERR_NON_MANIFOLD_EDGE);
  EXPECT_EQ(out, sentinel);
  const std::string msg = last_error();
  const std::string edge = "edge (" + std::to_string(std::min(a, b)) + "," +
                           std::to_string(std::max(a, b)) + ") has 3 triangles";
  EXPECT_NE(msg.find(edge), std::string::npos) << msg;
  // The triangles on the edge, in increasing order: OpenMesh's two, then the new one.
  const std::string list = "(" + std::to_string(std::min(faces[0], faces[1])) + ", " +
                           std::to_string(std::max(faces[0], faces[1])) + ", " +
                           std::to_string(kCowF) + ")";
  EXPECT_NE(msg.find(edge + " " + list), std::string::npos) << msg << " (expected " << list << ")";
  EXPECT_EQ(pos, pos_copy);
  EXPECT_EQ(cow.triangles, tris_copy);
}
