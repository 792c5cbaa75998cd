// elastic-cow through OpenMesh (and a plain reader, and CGAL) into the C API.
#include "reference/reference.hpp"
#include "test_support.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <meshseq.hpp>
#include <sstream>
#include <unistd.h>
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

// --- Bad input built from OpenMesh-loaded meshes, corrupted on purpose ---
// (The hand-made tetrahedron cases are in test_c_api.cpp; these use the real
// mesh so that the culprit must be found among thousands of triangles.)

namespace {

// Frames k0..k0+n-1 of elastic-cow read with OpenMesh, frame-major.
std::vector<double> cow_frames_openmesh(const std::string& data, int k0, int n,
                                        std::vector<std::uint32_t>& tris) {
  std::vector<double> pos;
  for (int k = k0; k < k0 + n; ++k) {
    const TriangleMesh m =
        meshseq_ref::read_obj_openmesh(meshseq_test::frame_path(data + "/elastic-cow", k));
    if (k == k0) tris = m.triangles;
    pos.insert(pos.end(), m.positions.begin(), m.positions.end());
  }
  return pos;
}

auto* const kSentinel = reinterpret_cast<meshseq_sequence*>(std::uintptr_t{0x5e9});

}  // namespace

TEST(RealDataBadInput, IndexOutOfRangeOnTheCowIsNamed) {
  MESHSEQ_REQUIRE_DATA(data);
  std::vector<std::uint32_t> tris;
  const std::vector<double> pos = cow_frames_openmesh(data, 0, 2, tris);
  tris[3 * 4321 + 1] = std::uint32_t(kCowV);  // one past the end
  const auto tris_copy = tris;
  const auto pos_copy = pos;
  meshseq_sequence* out = kSentinel;
  EXPECT_EQ(meshseq_sequence_new_f64(kCowV, kCowF, 2, tris.data(), pos.data(), nullptr, nullptr, &out),
            MESHSEQ_ERR_INDEX_OUT_OF_RANGE);
  EXPECT_EQ(out, kSentinel);
  const std::string msg = last_error();
  EXPECT_NE(msg.find("triangle 4321 corner 1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("2904"), std::string::npos) << msg;
  EXPECT_EQ(tris, tris_copy);
  EXPECT_EQ(pos, pos_copy);
}

TEST(RealDataBadInput, NanCoordinateOnTheCowIsNamed) {
  MESHSEQ_REQUIRE_DATA(data);
  std::vector<std::uint32_t> tris;
  std::vector<double> pos = cow_frames_openmesh(data, 0, 3, tris);
  pos[(2 * kCowV + 1234) * 3 + 1] = std::numeric_limits<double>::quiet_NaN();  // frame 2, vertex 1234, y
  const std::vector<float> posf(pos.begin(), pos.end());
  const auto tris_copy = tris;
  meshseq_sequence* out = kSentinel;
  EXPECT_EQ(meshseq_sequence_new_f64(kCowV, kCowF, 3, tris.data(), pos.data(), nullptr, nullptr, &out),
            MESHSEQ_ERR_NON_FINITE_POSITION);
  EXPECT_EQ(out, kSentinel);
  for (const char* f : {"frame 2 vertex 1234", "NaN", "(y)"}) {
    EXPECT_NE(last_error().find(f), std::string::npos) << last_error();
  }
  EXPECT_EQ(meshseq_sequence_new_f32(kCowV, kCowF, 3, tris.data(), posf.data(), nullptr, nullptr, &out),
            MESHSEQ_ERR_NON_FINITE_POSITION);
  EXPECT_EQ(out, kSentinel);
  EXPECT_NE(last_error().find("frame 2 vertex 1234"), std::string::npos) << last_error();
  EXPECT_TRUE(std::isnan(pos[(2 * kCowV + 1234) * 3 + 1]));
  EXPECT_EQ(tris, tris_copy);
}

// Two OpenMesh frames of different meshes (cow, samba) are the caller's size
// error: the wrapper refuses the position array before calling the library.
TEST(RealDataBadInput, FramesOfDifferentMeshesAreASizeError) {
  MESHSEQ_REQUIRE_DATA(data);
  const TriangleMesh cow =
      meshseq_ref::read_obj_openmesh(meshseq_test::frame_path(data + "/elastic-cow", 0));
  const std::string samba_path = meshseq_test::frame_path(data + "/samba", 0);
  struct stat st {};
  if (stat(samba_path.c_str(), &st) != 0) {
    if (meshseq_test::under_ci()) FAIL() << "CI=true but " << samba_path << " is missing";
    GTEST_SKIP() << "skipping: " << samba_path << " is missing";
  }
  const TriangleMesh samba = meshseq_ref::read_obj_openmesh(samba_path);
  ASSERT_NE(cow.n_vertices(), samba.n_vertices());
  std::vector<double> pos = cow.positions;
  pos.insert(pos.end(), samba.positions.begin(), samba.positions.end());
  try {
    (void)meshseq::Sequence::from_f64(kCowV, cow.triangles, 2, pos);
    ADD_FAILURE() << "two meshes of different sizes were accepted";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("positions has " + std::to_string(pos.size()) + " elements, expected " +
                       std::to_string(2 * 3 * kCowV)),
              std::string::npos)
        << msg;
  }
}

namespace {

// A temporary folder removed with its files at the end of the scope.
struct TempDir {
  std::string path;
  std::vector<std::string> files;
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/meshseq-test-XXXXXX";
    std::vector<char> buf(tmpl.begin(), tmpl.end());
    buf.push_back('\0');
    if (mkdtemp(buf.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path = buf.data();
  }
  void copy(const std::string& from, const std::string& name,
            const std::function<std::string(const std::string&)>& edit = nullptr) {
    std::ifstream in(from, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    std::ofstream(path + "/" + name, std::ios::binary) << (edit ? edit(text.str()) : text.str());
    files.push_back(path + "/" + name);
  }
  ~TempDir() {
    for (const std::string& f : files) std::remove(f.c_str());
    rmdir(path.c_str());
  }
};

}  // namespace

// meshseq_sequence_read_obj_dir on a folder whose third frame is another
// mesh, or whose second frame has another face list: MESHSEQ_ERR_FRAME_MISMATCH
// naming the file; `out` untouched.
TEST(RealDataBadInput, ReadObjDirNamesTheMismatchingFrame) {
  MESHSEQ_REQUIRE_DATA(data);
  const std::string cow = data + "/elastic-cow", samba0 = meshseq_test::frame_path(data + "/samba", 0);
  struct stat st {};
  if (stat(samba0.c_str(), &st) != 0) {
    if (meshseq_test::under_ci()) FAIL() << "CI=true but " << samba0 << " is missing";
    GTEST_SKIP() << "skipping: " << samba0 << " is missing";
  }
  {
    TempDir dir;
    dir.copy(meshseq_test::frame_path(cow, 0), "frame-000.obj");
    dir.copy(meshseq_test::frame_path(cow, 1), "frame-001.obj");
    dir.copy(samba0, "frame-002.obj");
    meshseq_sequence* out = kSentinel;
    EXPECT_EQ(meshseq_sequence_read_obj_dir(dir.path.c_str(), nullptr, nullptr, &out),
              MESHSEQ_ERR_FRAME_MISMATCH);
    EXPECT_EQ(out, kSentinel);
    if (out != kSentinel) meshseq_sequence_free(out);
    const std::string msg = last_error();
    EXPECT_NE(msg.find("frame-002.obj: 9971 vertices"), std::string::npos) << msg;
    EXPECT_NE(msg.find("2904"), std::string::npos) << msg;
  }
  {
    // Same vertex count, the first face (1 2 3) replaced by another
    // (valid-looking) triangle.
    TempDir dir;
    dir.copy(meshseq_test::frame_path(cow, 0), "frame-000.obj");
    dir.copy(meshseq_test::frame_path(cow, 1), "frame-001.obj", [](const std::string& t) {
      const std::size_t f = t.find("\nf ");
      const std::size_t end = t.find('\n', f + 1);
      return t.substr(0, f) + "\nf 1 2 4" + t.substr(end);
    });
    meshseq_sequence* out = kSentinel;
    EXPECT_EQ(meshseq_sequence_read_obj_dir(dir.path.c_str(), nullptr, nullptr, &out),
              MESHSEQ_ERR_FRAME_MISMATCH);
    EXPECT_EQ(out, kSentinel);
    if (out != kSentinel) meshseq_sequence_free(out);
    const std::string msg = last_error();
    EXPECT_NE(msg.find("frame-001.obj: its face list differs"), std::string::npos) << msg;
    EXPECT_NE(msg.find("first at face 0"), std::string::npos) << msg;
  }
}

// A zero-area triangle on the cow (its third corner moved to the midpoint of
// the other two, in both frames, so nothing else degenerates or collapses):
// refused under the fail policy, counted under skip; a Laplacian with the
// fail policy refuses the accepted sequence, one with skip gives finite
// coefficients.
TEST(RealDataBadInput, ZeroAreaTriangleOnTheCowUnderBothPolicies) {
  MESHSEQ_REQUIRE_DATA(data);
  std::vector<std::uint32_t> tris;
  std::vector<double> pos = cow_frames_openmesh(data, 0, 1, tris);
  const std::size_t f = 2500;
  const std::uint32_t a = tris[3 * f], b = tris[3 * f + 1], c = tris[3 * f + 2];
  for (int d = 0; d < 3; ++d) pos[3 * c + d] = 0.5 * (pos[3 * a + d] + pos[3 * b + d]);
  // Frame 1: frame 0 translated.
  const std::size_t n = pos.size();
  for (std::size_t i = 0; i < n; ++i) pos.push_back(pos[i] + (i % 3 == 0 ? 0.01 : 0.0));
  const auto pos_copy = pos;
  const auto tris_copy = tris;

  meshseq_sequence_options opts;
  ASSERT_EQ(meshseq_sequence_options_default(&opts), MESHSEQ_OK);
  opts.degenerate_policy = MESHSEQ_DEGENERATE_FAIL;
  meshseq_sequence* out = kSentinel;
  EXPECT_EQ(meshseq_sequence_new_f64(kCowV, kCowF, 2, tris.data(), pos.data(), nullptr, &opts, &out),
            MESHSEQ_ERR_ZERO_AREA_TRIANGLE);
  EXPECT_EQ(out, kSentinel);
  EXPECT_NE(last_error().find("triangle 2500 has zero area in frame 0"), std::string::npos)
      << last_error();

  opts.degenerate_policy = MESHSEQ_DEGENERATE_SKIP;
  meshseq_sequence* raw = nullptr;
  ASSERT_EQ(meshseq_sequence_new_f64(kCowV, kCowF, 2, tris.data(), pos.data(), nullptr, &opts, &raw),
            MESHSEQ_OK)
      << last_error();
  Sequence seq(raw);
  std::size_t zero = 99, collapsing = 99;
  ASSERT_EQ(meshseq_sequence_degenerate_counts(seq.get(), &zero, &collapsing), MESHSEQ_OK);
  EXPECT_EQ(zero, 2u) << "triangle 2500 in frames 0 and 1";
  EXPECT_EQ(collapsing, 0u);
  EXPECT_EQ(pos, pos_copy);
  EXPECT_EQ(tris, tris_copy);

  meshseq_laplacian_options lopts;
  ASSERT_EQ(meshseq_laplacian_options_default(&lopts), MESHSEQ_OK);
  auto* const lap_sentinel = reinterpret_cast<meshseq_laplacian*>(std::uintptr_t{0x1a9});
  meshseq_laplacian* lap = lap_sentinel;
  lopts.degenerate_policy = MESHSEQ_DEGENERATE_FAIL;
  EXPECT_EQ(meshseq_laplacian_new(seq.get(), &lopts, &lap), MESHSEQ_ERR_ZERO_AREA_TRIANGLE);
  EXPECT_EQ(lap, lap_sentinel);
  EXPECT_NE(last_error().find("triangle 2500 has zero area in frame 0 (degenerate policy: fail)"),
            std::string::npos)
      << last_error();
  lopts.degenerate_policy = MESHSEQ_DEGENERATE_SKIP;
  ASSERT_EQ(meshseq_laplacian_new(seq.get(), &lopts, &lap), MESHSEQ_OK) << last_error();
  std::size_t n_all = 0, nnz = 0;
  ASSERT_EQ(meshseq_laplacian_dims(lap, nullptr, nullptr, &n_all, &nnz, nullptr), MESHSEQ_OK);
  std::vector<double> m(n_all);
  ASSERT_EQ(meshseq_laplacian_mass(lap, m.data(), m.size()), MESHSEQ_OK);
  for (const double x : m) {
    EXPECT_TRUE(std::isfinite(x) && x > 0);
  }
  meshseq_sparse_view view{};
  ASSERT_EQ(meshseq_laplacian_view(lap, MESHSEQ_MATRIX_SYMMETRIC, MESHSEQ_FORMAT_CSR, &view), MESHSEQ_OK);
  for (std::size_t i = 0; i < view.nnz; ++i) ASSERT_TRUE(std::isfinite(view.values[i])) << i;
  meshseq_laplacian_free(lap);
}
