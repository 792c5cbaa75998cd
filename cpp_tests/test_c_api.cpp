// The C API on small hand-made meshes: every validation error, NULL
// arguments, caller buffers, the last-error channel and versions.
#include "test_support.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

using meshseq_test::last_error;
using meshseq_test::Sequence;

namespace {

meshseq_sequence* const kSentinel = reinterpret_cast<meshseq_sequence*>(std::uintptr_t{0xbad5eed});

// All arguments of meshseq_sequence_new_*; T is double (new_f64) or float (new_f32).
template <typename T>
struct Input {
  std::size_t n_vertices = 0, n_triangles = 0, n_frames = 0;
  std::vector<std::uint32_t> triangles;
  std::vector<T> positions;
  std::vector<double> times;  // empty: pass NULL
  bool with_opts = false;
  meshseq_sequence_options opts{};

  void set(std::size_t frame, std::size_t vertex, int axis, T value) {
    positions.at((frame * n_vertices + vertex) * 3 + axis) = value;
  }
  T get(std::size_t frame, std::size_t vertex, int axis) const {
    return positions.at((frame * n_vertices + vertex) * 3 + axis);
  }
};

// A tetrahedron p0=(0,0,0), p1=(1,0,0), p2=(0.3,1,0), p3=(0.3,0.3,1),
// translated by (0.1k, 0, 0.05k) in frame k. Triangle 3 is (0,1,2).
template <typename T>
Input<T> tetrahedron(std::size_t n_frames) {
  Input<T> in;
  in.n_vertices = 4;
  in.n_triangles = 4;
  in.n_frames = n_frames;
  in.triangles = {0, 3, 1, 1, 3, 2, 0, 2, 3, 0, 1, 2};
  const double base[4][3] = {{0, 0, 0}, {1, 0, 0}, {0.3, 1, 0}, {0.3, 0.3, 1}};
  for (std::size_t k = 0; k < n_frames; ++k) {
    for (const auto& p : base) {
      in.positions.push_back(T(p[0] + 0.1 * double(k)));
      in.positions.push_back(T(p[1]));
      in.positions.push_back(T(p[2] + 0.05 * double(k)));
    }
  }
  meshseq_sequence_options_default(&in.opts);
  return in;
}

meshseq_status create_raw(std::size_t v, std::size_t f, std::size_t k, const std::uint32_t* tris,
                          const double* pos, const double* times,
                          const meshseq_sequence_options* opts, meshseq_sequence** out) {
  return meshseq_sequence_new_f64(v, f, k, tris, pos, times, opts, out);
}
meshseq_status create_raw(std::size_t v, std::size_t f, std::size_t k, const std::uint32_t* tris,
                          const float* pos, const double* times,
                          const meshseq_sequence_options* opts, meshseq_sequence** out) {
  return meshseq_sequence_new_f32(v, f, k, tris, pos, times, opts, out);
}

template <typename T>
meshseq_status create(const Input<T>& in, meshseq_sequence** out) {
  return create_raw(in.n_vertices, in.n_triangles, in.n_frames, in.triangles.data(),
                    in.positions.data(), in.times.empty() ? nullptr : in.times.data(),
                    in.with_opts ? &in.opts : nullptr, out);
}

template <typename T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  // memcmp on the null data() of empty vectors is undefined (UBSan).
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// Creation must fail with `want`, a message containing every fragment, the
// out-pointer untouched and the caller's arrays unchanged.
template <typename T>
void expect_rejected(const Input<T>& in, meshseq_status want,
                     const std::vector<std::string>& fragments) {
  const Input<T> copy = in;
  meshseq_sequence* out = kSentinel;
  const meshseq_status got = create(in, &out);
  const std::string msg = last_error();
  EXPECT_EQ(got, want) << "status " << got << " (" << meshseq_status_str(got) << "): " << msg;
  EXPECT_EQ(out, kSentinel) << "the out handle was written on failure";
  if (got == MESHSEQ_OK && out != kSentinel) {
    meshseq_sequence_free(out);
  }
  for (const std::string& fragment : fragments) {
    EXPECT_NE(msg.find(fragment), std::string::npos)
        << "message \"" << msg << "\" lacks \"" << fragment << "\"";
  }
  EXPECT_TRUE(same_bytes(in.triangles, copy.triangles)) << "triangles modified";
  EXPECT_TRUE(same_bytes(in.positions, copy.positions)) << "positions modified";
  EXPECT_TRUE(same_bytes(in.times, copy.times)) << "times modified";
  EXPECT_EQ(0, std::memcmp(&in.opts, &copy.opts, sizeof in.opts)) << "options modified";
  // The same detail through the copying interface.
  std::size_t needed = 0;
  std::vector<char> buf(msg.size() + 1, 'x');
  EXPECT_EQ(meshseq_last_error_copy(buf.data(), buf.size(), &needed), MESHSEQ_OK);
  EXPECT_EQ(needed, msg.size() + 1);
  EXPECT_EQ(std::string(buf.data()), msg);
}

template <typename T>
Sequence expect_created(const Input<T>& in) {
  meshseq_sequence* out = kSentinel;
  const meshseq_status got = create(in, &out);
  EXPECT_EQ(got, MESHSEQ_OK) << meshseq_status_str(got) << ": " << last_error();
  if (got != MESHSEQ_OK) {
    return Sequence();
  }
  EXPECT_NE(out, kSentinel);
  EXPECT_NE(out, nullptr);
  return Sequence(out);
}

template <typename T>
class Validation : public ::testing::Test {};
using Precisions = ::testing::Types<double, float>;
TYPED_TEST_SUITE(Validation, Precisions);

}  // namespace

TYPED_TEST(Validation, TheTetrahedronIsValid) {
  const auto in = tetrahedron<TypeParam>(3);
  const Sequence seq = expect_created(in);
  ASSERT_TRUE(seq);
  std::size_t v = 0, f = 0, k = 0, e = 0;
  ASSERT_EQ(meshseq_sequence_counts(seq.get(), &v, &f, &k, &e), MESHSEQ_OK);
  EXPECT_EQ(v, 4u);
  EXPECT_EQ(f, 4u);
  EXPECT_EQ(k, 3u);
  EXPECT_EQ(e, 6u);
  std::uint32_t edges[12];
  ASSERT_EQ(meshseq_sequence_edges(seq.get(), edges, 12), MESHSEQ_OK);
  const std::uint32_t want[12] = {0, 1, 0, 2, 0, 3, 1, 2, 1, 3, 2, 3};
  EXPECT_EQ(0, std::memcmp(edges, want, sizeof want));
}

TYPED_TEST(Validation, TooFewFrames) {
  expect_rejected(tetrahedron<TypeParam>(1), MESHSEQ_ERR_TOO_FEW_FRAMES, {"K=1"});
  auto none = tetrahedron<TypeParam>(2);
  none.n_frames = 0;
  expect_rejected(none, MESHSEQ_ERR_TOO_FEW_FRAMES, {"K=0"});
}

TYPED_TEST(Validation, IndexOutOfRange) {
  auto in = tetrahedron<TypeParam>(2);
  in.triangles[3 * 2 + 1] = 4;
  expect_rejected(in, MESHSEQ_ERR_INDEX_OUT_OF_RANGE,
                  {"triangle 2 corner 1 has vertex index 4, but V=4"});
  in = tetrahedron<TypeParam>(2);
  in.triangles[3 * 3 + 2] = 0xffffffffu;
  expect_rejected(in, MESHSEQ_ERR_INDEX_OUT_OF_RANGE, {"triangle 3 corner 2", "4294967295"});
}

TYPED_TEST(Validation, RepeatedVertex) {
  auto in = tetrahedron<TypeParam>(2);
  in.triangles[3 * 1 + 2] = 1;  // (1, 3, 1)
  expect_rejected(in, MESHSEQ_ERR_REPEATED_VERTEX, {"triangle 1 repeats vertex 1"});
}

TYPED_TEST(Validation, DuplicateTriangle) {
  auto in = tetrahedron<TypeParam>(2);
  in.triangles[3 * 3 + 0] = 3;  // (3, 0, 2): triangle 2 (0, 2, 3) again
  in.triangles[3 * 3 + 1] = 0;
  in.triangles[3 * 3 + 2] = 2;
  expect_rejected(in, MESHSEQ_ERR_DUPLICATE_TRIANGLE,
                  {"triangles 2 and 3 are duplicates (vertices 0, 2, 3)"});
}

TYPED_TEST(Validation, NonManifoldEdge) {
  // A fifth vertex and a third triangle on edge (0, 1).
  auto in = tetrahedron<TypeParam>(2);
  const auto base = in;
  in.n_vertices = 5;
  in.n_triangles = 5;
  in.triangles.insert(in.triangles.end(), {1, 0, 4});
  in.positions.clear();
  for (std::size_t k = 0; k < 2; ++k) {
    for (std::size_t i = 0; i < 4; ++i) {
      for (int c = 0; c < 3; ++c) {
        in.positions.push_back(base.get(k, i, c));
      }
    }
    in.positions.insert(in.positions.end(), {TypeParam(0.5), TypeParam(-1), TypeParam(0.5)});
  }
  expect_rejected(in, MESHSEQ_ERR_NON_MANIFOLD_EDGE, {"edge (0,1) has 3 triangles (0, 3, 4)"});
}

TYPED_TEST(Validation, IsolatedVertex) {
  auto in = tetrahedron<TypeParam>(2);
  const auto base = in;
  in.n_vertices = 5;
  in.positions.clear();
  for (std::size_t k = 0; k < 2; ++k) {
    for (std::size_t i = 0; i < 4; ++i) {
      for (int c = 0; c < 3; ++c) {
        in.positions.push_back(base.get(k, i, c));
      }
    }
    in.positions.insert(in.positions.end(), {TypeParam(2), TypeParam(2), TypeParam(2)});
  }
  expect_rejected(in, MESHSEQ_ERR_ISOLATED_VERTEX, {"vertex 4 belongs to no triangle"});
}

TYPED_TEST(Validation, EmptyCounts) {
  auto in = tetrahedron<TypeParam>(2);
  in.n_triangles = 0;
  expect_rejected(in, MESHSEQ_ERR_INVALID_ARGUMENT, {"F=0"});
  in = tetrahedron<TypeParam>(2);
  in.n_vertices = 0;
  expect_rejected(in, MESHSEQ_ERR_INVALID_ARGUMENT, {"V=0"});
}

TYPED_TEST(Validation, NonFinitePositions) {
  auto in = tetrahedron<TypeParam>(3);
  in.set(1, 2, 1, std::numeric_limits<TypeParam>::quiet_NaN());
  expect_rejected(in, MESHSEQ_ERR_NON_FINITE_POSITION, {"frame 1 vertex 2", "NaN", "(y)"});
  in = tetrahedron<TypeParam>(3);
  in.set(2, 3, 2, std::numeric_limits<TypeParam>::infinity());
  expect_rejected(in, MESHSEQ_ERR_NON_FINITE_POSITION, {"frame 2 vertex 3", "infinite", "(z)"});
  in = tetrahedron<TypeParam>(3);
  in.set(0, 1, 0, -std::numeric_limits<TypeParam>::infinity());
  expect_rejected(in, MESHSEQ_ERR_NON_FINITE_POSITION, {"frame 0 vertex 1", "infinite", "(x)"});
}

TYPED_TEST(Validation, NonFiniteTimes) {
  auto in = tetrahedron<TypeParam>(3);
  in.times = {0.0, 1.0, std::numeric_limits<double>::quiet_NaN()};
  expect_rejected(in, MESHSEQ_ERR_NON_FINITE_TIME, {"t[2]=NaN"});
  in.times = {0.0, std::numeric_limits<double>::infinity(), 3.0};
  expect_rejected(in, MESHSEQ_ERR_NON_FINITE_TIME, {"t[1]=inf"});
}

TYPED_TEST(Validation, TimesNotIncreasing) {
  auto in = tetrahedron<TypeParam>(5);
  in.times = {0.0, 0.5, 1.0, 2.0, 2.0};
  expect_rejected(in, MESHSEQ_ERR_TIMES_NOT_INCREASING, {"times must increase: t[4]=2 after t[3]=2"});
  in.times = {0.0, 1.5, 1.25, 2.0, 3.0};
  expect_rejected(in, MESHSEQ_ERR_TIMES_NOT_INCREASING, {"t[2]=1.25 after t[1]=1.5"});
}

TYPED_TEST(Validation, ZeroAreaTriangle) {
  // Vertex 2 of frame 2 on the segment (p0, p1): triangle 3 = (0, 1, 2) is flat.
  auto in = tetrahedron<TypeParam>(3);
  in.set(2, 2, 0, TypeParam(0.7));
  in.set(2, 2, 1, in.get(2, 0, 1));
  in.set(2, 2, 2, in.get(2, 0, 2));
  in.with_opts = true;
  in.opts.degenerate_policy = MESHSEQ_DEGENERATE_FAIL;
  expect_rejected(in, MESHSEQ_ERR_ZERO_AREA_TRIANGLE, {"triangle 3 has zero area in frame 2"});

  in.opts.degenerate_policy = MESHSEQ_DEGENERATE_SKIP;
  const Sequence seq = expect_created(in);
  ASSERT_TRUE(seq);
  std::size_t zero = 99, collapsing = 99;
  ASSERT_EQ(meshseq_sequence_degenerate_counts(seq.get(), &zero, &collapsing), MESHSEQ_OK);
  EXPECT_EQ(zero, 1u);
  EXPECT_EQ(collapsing, 0u) << "an interval ending on a flat triangle is not a collapse";
}

TYPED_TEST(Validation, CollapsingTriangle) {
  // Between frames 1 and 2 the apex p2 of triangle 3 = (0, 1, 2) passes
  // through the opposite edge (p0, p1): y goes from 1 to -1.
  auto in = tetrahedron<TypeParam>(3);
  in.set(2, 2, 1, TypeParam(-1));
  expect_rejected(in, MESHSEQ_ERR_COLLAPSING_TRIANGLE,
                  {"triangle 3 collapses between frames 1 and 2"});

  in.with_opts = true;
  in.opts.degenerate_policy = MESHSEQ_DEGENERATE_SKIP;
  const Sequence seq = expect_created(in);
  ASSERT_TRUE(seq);
  std::size_t zero = 99, collapsing = 99;
  ASSERT_EQ(meshseq_sequence_degenerate_counts(seq.get(), &zero, &collapsing), MESHSEQ_OK);
  EXPECT_EQ(zero, 0u);
  EXPECT_EQ(collapsing, 1u);
  // Only the apex's sideways motion: the area never vanishes.
  auto sideways = tetrahedron<TypeParam>(3);
  sideways.set(2, 2, 0, TypeParam(1.5));
  expect_created(sideways);
}

TYPED_TEST(Validation, SizeOverflow) {
  const std::size_t max = std::numeric_limits<std::size_t>::max();
  auto in = tetrahedron<TypeParam>(2);
  // Counts beyond 32-bit indices are refused before any size is computed.
  in.n_vertices = max / 2 + 1;  // V*K would overflow
  expect_rejected(in, MESHSEQ_ERR_SIZE_OVERFLOW, {"V=" + std::to_string(max / 2 + 1)});
  in = tetrahedron<TypeParam>(2);
  in.n_vertices = max / 6 + 1;  // V*K would fit, V*K*3 not
  expect_rejected(in, MESHSEQ_ERR_SIZE_OVERFLOW, {"V=" + std::to_string(max / 6 + 1)});
  in = tetrahedron<TypeParam>(2);
  in.n_triangles = max / 3 + 1;  // 3*F would overflow
  expect_rejected(in, MESHSEQ_ERR_SIZE_OVERFLOW, {"3*F", std::to_string(max / 3 + 1)});
  // V*K*3 overflowing size_t with V within 32 bits: K is the culprit.
  in = tetrahedron<TypeParam>(2);
  in.n_frames = max / 4;
  expect_rejected(in, MESHSEQ_ERR_SIZE_OVERFLOW, {"V*K"});
}

// Sizes whose element count fits size_t but whose byte size exceeds
// PTRDIFF_MAX: no array can be that large and indices are uint32_t, so the
// status is MESHSEQ_ERR_SIZE_OVERFLOW (not out of memory), before anything
// behind the pointers is read.
TYPED_TEST(Validation, ByteSizeBeyondPtrdiffMaxIsASizeOverflow) {
  const std::size_t max_elems = std::size_t(PTRDIFF_MAX) / sizeof(TypeParam);
  auto in = tetrahedron<TypeParam>(2);
  // V*K*3 = max_elems + a few: fits size_t, its byte size does not fit ptrdiff_t.
  in.n_vertices = max_elems / 6 + 1;
  expect_rejected(in, MESHSEQ_ERR_SIZE_OVERFLOW, {std::to_string(in.n_vertices)});
  in = tetrahedron<TypeParam>(2);
  in.n_triangles = std::size_t(PTRDIFF_MAX) / sizeof(std::uint32_t) / 3 + 1;
  expect_rejected(in, MESHSEQ_ERR_SIZE_OVERFLOW, {std::to_string(in.n_triangles)});
}

TYPED_TEST(Validation, Options) {
  auto in = tetrahedron<TypeParam>(2);
  in.with_opts = true;
  in.opts.struct_size = sizeof(meshseq_sequence_options) + 8;  // a newer struct
  expect_rejected(in, MESHSEQ_ERR_INVALID_ARGUMENT,
                  {"struct_size is " + std::to_string(sizeof(meshseq_sequence_options) + 8)});
  in.opts.struct_size = 0;
  expect_rejected(in, MESHSEQ_ERR_INVALID_ARGUMENT, {"struct_size is 0"});
  in.opts.struct_size = sizeof(meshseq_sequence_options);
  in.opts.degenerate_policy = 7;
  expect_rejected(in, MESHSEQ_ERR_INVALID_ARGUMENT, {"degenerate_policy is 7"});
  // An older, shorter struct keeps the defaults of the fields it lacks.
  in.opts.struct_size = sizeof(std::size_t);
  expect_created(in);
}

TEST(Options, DefaultsSetStructSize) {
  meshseq_sequence_options opts;
  std::memset(&opts, 0xab, sizeof opts);
  ASSERT_EQ(meshseq_sequence_options_default(&opts), MESHSEQ_OK);
  EXPECT_EQ(opts.struct_size, sizeof(meshseq_sequence_options));
  EXPECT_EQ(opts.degenerate_policy, std::uint32_t{MESHSEQ_DEGENERATE_FAIL});
}

TEST(NullArguments, Constructors) {
  const auto in = tetrahedron<double>(2);
  const auto inf = tetrahedron<float>(2);
  meshseq_sequence* out = kSentinel;
  EXPECT_EQ(meshseq_sequence_new_f64(4, 4, 2, nullptr, in.positions.data(), nullptr, nullptr, &out),
            MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_NE(last_error().find("`triangles`"), std::string::npos) << last_error();
  EXPECT_EQ(meshseq_sequence_new_f64(4, 4, 2, in.triangles.data(), nullptr, nullptr, nullptr, &out),
            MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_NE(last_error().find("`positions`"), std::string::npos) << last_error();
  EXPECT_EQ(meshseq_sequence_new_f32(4, 4, 2, inf.triangles.data(), nullptr, nullptr, nullptr, &out),
            MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_NE(last_error().find("`positions`"), std::string::npos) << last_error();
  EXPECT_EQ(out, kSentinel);
  EXPECT_EQ(meshseq_sequence_new_f64(4, 4, 2, in.triangles.data(), in.positions.data(), nullptr,
                                     nullptr, nullptr),
            MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_NE(last_error().find("`out`"), std::string::npos) << last_error();
  EXPECT_EQ(meshseq_sequence_new_f32(4, 4, 2, inf.triangles.data(), inf.positions.data(), nullptr,
                                     nullptr, nullptr),
            MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_NE(last_error().find("`out`"), std::string::npos) << last_error();

  EXPECT_EQ(meshseq_sequence_read_obj_dir(nullptr, nullptr, nullptr, &out), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_NE(last_error().find("`dir`"), std::string::npos) << last_error();
  EXPECT_EQ(meshseq_sequence_read_obj_dir(".", nullptr, nullptr, nullptr), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_NE(last_error().find("`out`"), std::string::npos) << last_error();
  EXPECT_EQ(out, kSentinel);

  EXPECT_EQ(meshseq_sequence_options_default(nullptr), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_get_num_threads(nullptr), MESHSEQ_ERR_NULL_ARGUMENT);
  meshseq_sequence_free(nullptr);  // a no-op
}

TEST(NullArguments, Accessors) {
  const Sequence seq = expect_created(tetrahedron<double>(2));
  ASSERT_TRUE(seq);
  std::size_t n = 0;
  std::uint32_t idx[12];
  double d[12];
  float f[12];
  double lo[3] = {7, 7, 7}, hi[3] = {7, 7, 7};

  EXPECT_EQ(meshseq_sequence_counts(nullptr, &n, &n, &n, &n), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_NE(last_error().find("sequence"), std::string::npos) << last_error();
  EXPECT_EQ(meshseq_sequence_triangles(nullptr, idx, 12), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_sequence_triangles(seq.get(), nullptr, 12), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_sequence_edges(nullptr, idx, 12), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_sequence_edges(seq.get(), nullptr, 12), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_sequence_frame_positions_f64(nullptr, 0, d, 12), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_sequence_frame_positions_f64(seq.get(), 0, nullptr, 12), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_sequence_frame_positions_f32(nullptr, 0, f, 12), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_sequence_frame_positions_f32(seq.get(), 0, nullptr, 12), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_sequence_times(nullptr, d, 2), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_sequence_times(seq.get(), nullptr, 2), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_sequence_bounding_box(nullptr, lo, hi), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_sequence_bounding_box(seq.get(), nullptr, hi), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(meshseq_sequence_bounding_box(seq.get(), lo, nullptr), MESHSEQ_ERR_NULL_ARGUMENT);
  EXPECT_EQ(lo[0], 7.0) << "out_min written although out_max is NULL";
  EXPECT_EQ(hi[0], 7.0);
  EXPECT_EQ(meshseq_sequence_degenerate_counts(nullptr, &n, &n), MESHSEQ_ERR_NULL_ARGUMENT);
  // Optional out-pointers may be NULL.
  EXPECT_EQ(meshseq_sequence_counts(seq.get(), nullptr, nullptr, nullptr, nullptr), MESHSEQ_OK);
  EXPECT_EQ(meshseq_sequence_degenerate_counts(seq.get(), nullptr, nullptr), MESHSEQ_OK);
}

TEST(Buffers, TooSmallLeavesTheBufferUntouched) {
  const Sequence seq = expect_created(tetrahedron<double>(3));
  ASSERT_TRUE(seq);
  {
    std::vector<std::uint32_t> buf(11, 0xfeedu);
    EXPECT_EQ(meshseq_sequence_triangles(seq.get(), buf.data(), buf.size()), MESHSEQ_ERR_BUFFER_TOO_SMALL);
    EXPECT_NE(last_error().find("holds 11 elements, 12 are needed"), std::string::npos) << last_error();
    EXPECT_EQ(buf, std::vector<std::uint32_t>(11, 0xfeedu));
    EXPECT_EQ(meshseq_sequence_edges(seq.get(), buf.data(), buf.size()), MESHSEQ_ERR_BUFFER_TOO_SMALL);
    EXPECT_EQ(buf, std::vector<std::uint32_t>(11, 0xfeedu));
    EXPECT_EQ(meshseq_sequence_triangles(seq.get(), buf.data(), 0), MESHSEQ_ERR_BUFFER_TOO_SMALL);
  }
  {
    std::vector<double> buf(11, -7.0);
    EXPECT_EQ(meshseq_sequence_frame_positions_f64(seq.get(), 1, buf.data(), buf.size()),
              MESHSEQ_ERR_BUFFER_TOO_SMALL);
    EXPECT_EQ(buf, std::vector<double>(11, -7.0));
    EXPECT_EQ(meshseq_sequence_times(seq.get(), buf.data(), 2), MESHSEQ_ERR_BUFFER_TOO_SMALL);
    EXPECT_NE(last_error().find("holds 2 elements, 3 are needed"), std::string::npos) << last_error();
    EXPECT_EQ(buf, std::vector<double>(11, -7.0));
  }
  {
    std::vector<float> buf(11, -7.0f);
    EXPECT_EQ(meshseq_sequence_frame_positions_f32(seq.get(), 2, buf.data(), buf.size()),
              MESHSEQ_ERR_BUFFER_TOO_SMALL);
    EXPECT_EQ(buf, std::vector<float>(11, -7.0f));
  }
  // A larger buffer: only the result is written.
  std::vector<std::uint32_t> big(20, 0xfeedu);
  ASSERT_EQ(meshseq_sequence_triangles(seq.get(), big.data(), big.size()), MESHSEQ_OK);
  EXPECT_EQ(big[11], 2u);
  EXPECT_EQ(big[12], 0xfeedu);
}

TEST(LastError, CopySizeQueryAndThreadLocality) {
  // Provoke a known failure.
  std::size_t n = 0;
  ASSERT_EQ(meshseq_sequence_counts(nullptr, &n, nullptr, nullptr, nullptr), MESHSEQ_ERR_NULL_ARGUMENT);
  const std::string msg = last_error();
  ASSERT_FALSE(msg.empty());

  std::size_t needed = 0;
  EXPECT_EQ(meshseq_last_error_copy(nullptr, 0, &needed), MESHSEQ_ERR_BUFFER_TOO_SMALL);
  EXPECT_EQ(needed, msg.size() + 1);
  std::vector<char> small(needed - 1, '#');
  EXPECT_EQ(meshseq_last_error_copy(small.data(), small.size(), &needed), MESHSEQ_ERR_BUFFER_TOO_SMALL);
  EXPECT_EQ(small, std::vector<char>(needed - 1, '#'));
  std::vector<char> exact(needed, '#');
  EXPECT_EQ(meshseq_last_error_copy(exact.data(), exact.size(), nullptr), MESHSEQ_OK);
  EXPECT_EQ(std::string(exact.data()), msg);
  EXPECT_EQ(exact.back(), '\0');
  EXPECT_EQ(last_error(), msg) << "copying changed the message";

  // A successful call keeps the last failure's message.
  ASSERT_EQ(meshseq_get_num_threads(&n), MESHSEQ_OK);
  EXPECT_EQ(last_error(), msg);

  // Another thread has its own (empty) message and failures there stay there.
  std::string other_before, other_after;
  std::thread([&] {
    other_before = meshseq_last_error_message();
    meshseq_sequence_triangles(nullptr, nullptr, 0);
    other_after = meshseq_last_error_message();
  }).join();
  EXPECT_EQ(other_before, "");
  EXPECT_NE(other_after.find("meshseq_sequence_triangles"), std::string::npos) << other_after;
  EXPECT_EQ(last_error(), msg);
}

TEST(Status, DescriptionsAreStaticAndDistinct) {
  const meshseq_status codes[] = {
      MESHSEQ_OK, MESHSEQ_ERR_NULL_ARGUMENT, MESHSEQ_ERR_INVALID_ARGUMENT, MESHSEQ_ERR_SIZE_OVERFLOW,
      MESHSEQ_ERR_OUT_OF_MEMORY, MESHSEQ_ERR_INTERNAL, MESHSEQ_ERR_POISONED,
      MESHSEQ_ERR_BUFFER_TOO_SMALL, MESHSEQ_ERR_DIMENSION_MISMATCH, MESHSEQ_ERR_TOO_FEW_FRAMES,
      MESHSEQ_ERR_INDEX_OUT_OF_RANGE, MESHSEQ_ERR_REPEATED_VERTEX, MESHSEQ_ERR_DUPLICATE_TRIANGLE,
      MESHSEQ_ERR_NON_MANIFOLD_EDGE, MESHSEQ_ERR_ISOLATED_VERTEX, MESHSEQ_ERR_NON_FINITE_POSITION,
      MESHSEQ_ERR_NON_FINITE_TIME, MESHSEQ_ERR_TIMES_NOT_INCREASING, MESHSEQ_ERR_ZERO_AREA_TRIANGLE,
      MESHSEQ_ERR_COLLAPSING_TRIANGLE, MESHSEQ_ERR_QUADRATURE_NOT_CONVERGED, MESHSEQ_ERR_NOT_CONVERGED,
      MESHSEQ_ERR_NOT_POSITIVE_DEFINITE, MESHSEQ_ERR_UNANCHORED, MESHSEQ_ERR_CANCELLED,
      MESHSEQ_ERR_IO, MESHSEQ_ERR_PARSE, MESHSEQ_ERR_FRAME_MISMATCH};
  const std::string unknown = meshseq_status_str(12345);
  EXPECT_EQ(unknown, "unknown status code");
  std::vector<std::string> seen;
  for (const meshseq_status c : codes) {
    const char* s = meshseq_status_str(c);
    ASSERT_NE(s, nullptr);
    EXPECT_NE(std::string(s), "") << c;
    EXPECT_NE(std::string(s), unknown) << "code " << c << " has no description";
    EXPECT_EQ(s, meshseq_status_str(c)) << "not a static string";
    for (const std::string& other : seen) {
      EXPECT_NE(other, s) << "code " << c;
    }
    seen.emplace_back(s);
  }
  EXPECT_EQ(MESHSEQ_OK, 0);
}

TEST(Versions, HeaderAndLibraryAgree) {
  EXPECT_EQ(meshseq_abi_version(), std::uint32_t{MESHSEQ_ABI_VERSION});
  const std::string header = std::to_string(MESHSEQ_VERSION_MAJOR) + "." +
                             std::to_string(MESHSEQ_VERSION_MINOR) + "." +
                             std::to_string(MESHSEQ_VERSION_PATCH);
  ASSERT_NE(meshseq_version(), nullptr);
  EXPECT_EQ(std::string(meshseq_version()), header);
}

TEST(Threads, PoolSizeIsSettable) {
  std::size_t n = 0;
  ASSERT_EQ(meshseq_set_num_threads(2), MESHSEQ_OK);
  ASSERT_EQ(meshseq_get_num_threads(&n), MESHSEQ_OK);
  EXPECT_EQ(n, 2u);
  ASSERT_EQ(meshseq_set_num_threads(1), MESHSEQ_OK);
  ASSERT_EQ(meshseq_get_num_threads(&n), MESHSEQ_OK);
  EXPECT_EQ(n, 1u);
  expect_created(tetrahedron<double>(2));  // work runs on the 1-thread pool
  ASSERT_EQ(meshseq_set_num_threads(0), MESHSEQ_OK);
  ASSERT_EQ(meshseq_get_num_threads(&n), MESHSEQ_OK);
  EXPECT_GE(n, 1u);
}
