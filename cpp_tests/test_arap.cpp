// Static key-frame ARAP through the C API against CGAL's
// Surface_mesh_deformation (ORIGINAL_ARAP), and a short end-to-end smoke
// test of every handle type (the memcheck configuration runs it under
// valgrind).
//
// Making the two solve the same problem:
//  * weights: ours are the clamped cotangent weights max((cot a + cot b)/2, 0)
//    of the frame (SPEC §6). CGAL 5.5's default for ORIGINAL_ARAP clamps each
//    cotangent separately, max(cot a, 0)/2 + max(cot b, 0)/2, so CGAL is
//    given our weights through a custom weight calculator (computed by the
//    checked CGAL/OpenMesh reference, then clamped).
//  * constraints: ROI = all vertices in both (so our ROI solve drops no edge
//    and anchors no ROI boundary, and CGAL has no fixed non-ROI vertices);
//    CGAL's control vertices = our handles = the moved handles plus a fixed
//    region whose targets are its rest positions. CGAL's constraints are hard,
//    ours soft (kappa = 1e5 x mean diagonal): a relative difference ~1e-5.
//  * iterations: ours runs an initial global solve (R = I) and then N
//    local/global iterations (N + 1 global solves); CGAL's deform(M) runs M
//    (global, local) pairs starting from R = I, i.e. M global solves. So ours
//    with max_iterations N (tolerance 1e-300, so it never stops early) is
//    compared with CGAL's M = N + 1 (set_tolerance(0), so all M run).
//
// SR-ARAP against CGAL's SRE_ARAP, the same way. Both add, in the local step
// of vertex i, alpha * A / d_i times the sum of the neighbours' transposed
// rotations to the covariance (A: surface area of the rest mesh, d_i: the
// valence); the global step is ARAP's. The one difference: CGAL's local step
// is a sequential sweep that reads the rotations already updated in the same
// sweep (Gauss-Seidel), ours reads the previous iteration's (Jacobi, so the
// result does not depend on the thread count). The iterates differ, the fixed
// point is the same, and with alpha * A far above a one-ring's ARAP term the
// rotations spread over the mesh slowly: on elastic-cow frame 0 the two
// differ by 3.8e-3 of the diagonal after 10 iterations, 8.9e-3 after 200,
// 5.6e-4 after 2000 and 6.2e-5 after 3000, each being then within 1e-3 of its
// own limit. (A sequential variant of our local step, tried once, matched
// CGAL to 1.3e-8 at every count.) So the comparison is made at the fixed
// point, on elastic-cow only: samba (V = 9971) needs well over 3000.
#include "test_support_data.hpp"

#include <cstdio>
#include <numeric>

using meshseq_test::make_sequence;
using meshseq_test::read_frame;
using meshseq_test::TriangleMesh;

namespace {

double diagonal(const std::vector<double>& p) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < p.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], p[i]);
    hi[i % 3] = std::max(hi[i % 3], p[i]);
  }
  return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                   (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

double dist2(const std::vector<double>& p, std::size_t i, std::size_t j) {
  double d = 0;
  for (int c = 0; c < 3; ++c) d += (p[3 * i + c] - p[3 * j + c]) * (p[3 * i + c] - p[3 * j + c]);
  return d;
}

// A limb lift: the lowest vertex (smallest y, Y is up) and every vertex
// within 6% of the diagonal of it move by (0.02, 0.08, 0.03) x diagonal;
// the vertices within 30% of the diagonal of the vertex farthest from it
// stay (targets = rest). Returns handles and targets.
struct Edit {
  std::vector<std::uint32_t> handles;
  std::vector<double> targets;
  std::size_t n_moved = 0;
};
Edit limb_lift(const TriangleMesh& m) {
  const std::vector<double>& p = m.positions;
  const std::size_t V = m.n_vertices();
  const double diag = diagonal(p);
  std::size_t low = 0;
  for (std::size_t i = 1; i < V; ++i)
    if (p[3 * i + 1] < p[3 * low + 1]) low = i;
  std::size_t far = 0;
  for (std::size_t i = 1; i < V; ++i)
    if (dist2(p, i, low) > dist2(p, far, low)) far = i;
  Edit e;
  const double move[3] = {0.02 * diag, 0.08 * diag, 0.03 * diag};
  for (std::size_t i = 0; i < V; ++i) {
    if (dist2(p, i, low) <= 0.06 * 0.06 * diag * diag) {
      e.handles.push_back(std::uint32_t(i));
      for (int c = 0; c < 3; ++c) e.targets.push_back(p[3 * i + c] + move[c]);
    }
  }
  e.n_moved = e.handles.size();
  for (std::size_t i = 0; i < V; ++i) {
    if (dist2(p, i, far) <= 0.3 * 0.3 * diag * diag) {
      e.handles.push_back(std::uint32_t(i));
      for (int c = 0; c < 3; ++c) e.targets.push_back(p[3 * i + c]);
    }
  }
  return e;
}

double max_deviation(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size() / 3; ++i) worst = std::max(worst, std::sqrt([&] {
    double d = 0;
    for (int c = 0; c < 3; ++c) d += (a[3 * i + c] - b[3 * i + c]) * (a[3 * i + c] - b[3 * i + c]);
    return d;
  }()));
  return worst;
}

class ArapVsCgal : public ::testing::TestWithParam<std::pair<std::string, int>> {};

// The clamped cotangent weights of `rest` from the reference (checked
// against OpenMesh), and the number of negative ones before clamping.
struct ClampedWeights {
  meshseq_ref::CotanReference ref;
  std::vector<double> clamped;
  std::size_t n_negative = 0;
};
ClampedWeights clamped_weights(const TriangleMesh& rest) {
  ClampedWeights w{meshseq_ref::cotan_reference_cgal(rest), {}, 0};
  const meshseq_ref::CotanReference om = meshseq_ref::cotan_reference_openmesh(rest);
  EXPECT_EQ(w.ref.edges, om.edges);
  double dw = 0;
  for (std::size_t e = 0; e < w.ref.weights.size(); ++e)
    dw = std::max(dw, std::abs(w.ref.weights[e] - om.weights[e]));
  EXPECT_LE(dw / meshseq_test::max_abs(w.ref.weights), 1e-12);
  for (const double x : w.ref.weights) {
    w.clamped.push_back(std::max(x, 0.0));
    w.n_negative += x < 0;
  }
  return w;
}

}  // namespace

// Same frame, ROI, handles, targets and iteration count: vertex positions
// agree within 1e-3 of the bounding-box diagonal.
TEST_P(ArapVsCgal, StaticKeyFrameEdit) {
  const std::string name = GetParam().first;
  const int frame = GetParam().second;
  MESHSEQ_REQUIRE_SEQUENCE(data, name);
  const TriangleMesh rest = read_frame(data, name, frame);
  const double diag = diagonal(rest.positions);
  const Edit edit = limb_lift(rest);
  ASSERT_GT(edit.n_moved, 10u);
  ASSERT_GT(edit.handles.size(), edit.n_moved + 10u);

  // Clamped weights from the reference, checked against OpenMesh first.
  const ClampedWeights w = clamped_weights(rest);
  const meshseq_ref::CotanReference& ref = w.ref;
  const std::vector<double>& clamped = w.clamped;
  const std::size_t n_negative = w.n_negative;

  const unsigned n_iterations = 10;
  const meshseq::Sequence seq = make_sequence({&rest, &rest});
  meshseq_arap_options opts = meshseq::Arap::default_options();
  opts.tolerance = 1e-300;
  opts.objective_tolerance = -1.0;  // the objective rule off too
  opts.max_iterations = n_iterations;
  opts.anderson_history = 0;  // CGAL's plain local/global iteration, step for step
  meshseq_arap_stats stats = meshseq::make_arap_stats();
  const std::vector<double> ours = meshseq::static_deform(seq, 0, {}, edit.handles, edit.targets,
                                                          &opts, &stats);
  EXPECT_EQ(stats.iterations, n_iterations);
  EXPECT_EQ(stats.converged, 0u);

  const meshseq_ref::CgalArapResult cgal =
      meshseq_ref::cgal_arap(rest, edit.handles, edit.targets, n_iterations + 1, &ref.edges, &clamped);
  const meshseq_ref::CgalArapResult cgal_own =
      meshseq_ref::cgal_arap(rest, edit.handles, edit.targets, n_iterations + 1);
  const meshseq_ref::CgalArapResult cgal_same_count =
      meshseq_ref::cgal_arap(rest, edit.handles, edit.targets, n_iterations, &ref.edges, &clamped);

  const double dev = max_deviation(ours, cgal.positions) / diag;
  const double moved = max_deviation(ours, rest.positions) / diag;
  std::vector<double> targets_ours;
  for (const std::uint32_t h : edit.handles)
    for (int c = 0; c < 3; ++c) targets_ours.push_back(ours[3 * h + c]);
  const double residual = max_deviation(targets_ours, edit.targets) / diag;
  std::printf("[ measured ] %s frame %d (V=%zu, %zu negative of %zu weights, %zu handles, %zu "
              "moved): max |ours - CGAL| / diag = %.3e (CGAL with its own per-cotangent clamping: "
              "%.3e; CGAL with %u instead of %u iterations: %.3e); largest displacement %.3e; "
              "handle residual %.2e\n",
              name.c_str(), frame, rest.n_vertices(), n_negative, clamped.size(), edit.handles.size(),
              edit.n_moved, dev, max_deviation(ours, cgal_own.positions) / diag, n_iterations,
              n_iterations + 1, max_deviation(ours, cgal_same_count.positions) / diag, moved,
              residual);
  EXPECT_GT(moved, 0.05) << "the edit must move the limb";
  EXPECT_LE(residual, 1e-3);
  EXPECT_LE(dev, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Frames, ArapVsCgal,
                         ::testing::Values(std::make_pair(std::string("elastic-cow"), 0),
                                           std::make_pair(std::string("samba"), 12)),
                         [](const ::testing::TestParamInfo<std::pair<std::string, int>>& p) {
                           std::string s = p.param.first + "_frame" + std::to_string(p.param.second);
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

class SrArapVsCgal : public ::testing::TestWithParam<std::pair<std::string, int>> {};

// SR-ARAP (alpha = 0.02, CGAL's default) on the same frame, ROI, handles,
// targets and iteration count as CGAL's SRE_ARAP, with the same weights,
// iterated to their common fixed point: vertex positions agree within 1e-3 of
// the bounding-box diagonal. The difference after 10 iterations is reported.
TEST_P(SrArapVsCgal, StaticKeyFrameEdit) {
  const std::string name = GetParam().first;
  const int frame = GetParam().second;
  MESHSEQ_REQUIRE_SEQUENCE(data, name);
  const TriangleMesh rest = read_frame(data, name, frame);
  const double diag = diagonal(rest.positions);
  const Edit edit = limb_lift(rest);
  ASSERT_GT(edit.n_moved, 10u);
  const ClampedWeights w = clamped_weights(rest);
  const meshseq::Sequence seq = make_sequence({&rest, &rest});
  meshseq_key_frame_options sr = meshseq::default_key_frame_options();
  sr.method = MESHSEQ_KEY_FRAME_SR_ARAP;
  EXPECT_EQ(sr.sr_alpha, 0.02);

  auto ours = [&](unsigned n, const meshseq_key_frame_options* method) {
    meshseq_arap_options opts = meshseq::Arap::default_options();
    opts.tolerance = 1e-300;
    opts.objective_tolerance = -1.0;  // the objective rule off too
    opts.max_iterations = n;
    meshseq_arap_stats stats = meshseq::make_arap_stats();
    std::vector<double> p =
        meshseq::static_deform(seq, 0, {}, edit.handles, edit.targets, &opts, &stats, method);
    EXPECT_EQ(stats.iterations, n);
    return p;
  };
  auto cgal = [&](unsigned n) {
    return meshseq_ref::cgal_sr_arap(rest, edit.handles, edit.targets, n + 1, sr.sr_alpha,
                                     w.ref.edges, w.clamped)
        .positions;
  };
  const unsigned n_iterations = 10, n_settled = 3000;
  const std::vector<double> sr_ours = ours(n_iterations, &sr);
  const std::vector<double> sr_cgal = cgal(n_iterations);
  const double dev = max_deviation(sr_ours, sr_cgal) / diag;
  const double dev_settled = max_deviation(ours(n_settled, &sr), cgal(n_settled)) / diag;
  const std::vector<double> arap_ours = ours(n_iterations, nullptr);
  const double sr_vs_arap = max_deviation(sr_ours, arap_ours) / diag;
  const double cgal_sr_vs_arap =
      max_deviation(sr_cgal, meshseq_ref::cgal_arap(rest, edit.handles, edit.targets,
                                                    n_iterations + 1, &w.ref.edges, &w.clamped)
                                 .positions) /
      diag;
  std::printf("[ measured ] %s frame %d SR-ARAP (alpha %.3g, V=%zu, %zu handles): max |ours - CGAL| "
              "/ diag = %.3e after %u iterations, %.3e after %u; SR-ARAP moves the result from "
              "ARAP's by %.3e (CGAL: %.3e); largest displacement %.3e\n",
              name.c_str(), frame, sr.sr_alpha, rest.n_vertices(), edit.handles.size(), dev,
              n_iterations, dev_settled, n_settled, sr_vs_arap, cgal_sr_vs_arap,
              max_deviation(sr_ours, rest.positions) / diag);
  EXPECT_GT(sr_vs_arap, 1e-2) << "the smoothness term must change the edit";
  EXPECT_LE(dev_settled, 1e-3);
}

INSTANTIATE_TEST_SUITE_P(Frames, SrArapVsCgal,
                         ::testing::Values(std::make_pair(std::string("elastic-cow"), 0)),
                         [](const ::testing::TestParamInfo<std::pair<std::string, int>>& p) {
                           std::string s = p.param.first + "_frame" + std::to_string(p.param.second);
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

// Three frames of elastic-cow through every handle type and the main calls
// (valgrind runs this; it also runs in the plain and sanitizer builds).
TEST(Smoke, CowThreeFramesEndToEnd) {
  MESHSEQ_REQUIRE_SEQUENCE(data, "elastic-cow");
  const TriangleMesh f0 = read_frame(data, "elastic-cow", 0), f1 = read_frame(data, "elastic-cow", 1),
                     f2 = read_frame(data, "elastic-cow", 2);
  meshseq::Sequence moved_from = make_sequence({&f0, &f1, &f2});
  const meshseq::Sequence seq = std::move(moved_from);
  const std::size_t V = f0.n_vertices(), K = 3, n = V * K;
  ASSERT_EQ(seq.counts().frames, K);

  const meshseq::Laplacian lap(seq);
  const meshseq::SparseMatrix w = lap.matrix(MESHSEQ_MATRIX_STIFFNESS, MESHSEQ_FORMAT_CSC);
  const meshseq_sparse_view view = lap.view(MESHSEQ_MATRIX_SYMMETRIC, MESHSEQ_FORMAT_CSR);
  EXPECT_EQ(view.nnz, w.values.size());
  EXPECT_EQ(lap.spatial_block(1).values.size(), lap.block_nnz());
  EXPECT_EQ(lap.temporal_block(1).size(), V);
  const std::vector<double> ones(n, 1.0);
  const std::vector<double> w1 = lap.apply(MESHSEQ_MATRIX_STIFFNESS, ones);
  EXPECT_LE(meshseq_test::max_abs(w1), 1e-9);

  // (M - W) x = M 1 has the solution x = 1 (W 1 = 0).
  meshseq_system sys = meshseq::Factor::default_system();
  sys.alpha = 1.0;
  const meshseq::Factor factor(lap, sys);
  const std::vector<double> x = factor.solve(lap.mass());
  for (const double xi : x) ASSERT_NEAR(xi, 1.0, 1e-8);
  const meshseq::Factor twice = factor.refactor(2.0);
  const std::vector<double> m = lap.mass();
  std::vector<double> two_m(m.size());
  for (std::size_t i = 0; i < m.size(); ++i) two_m[i] = 2.0 * m[i];
  for (const double xi : twice.solve(two_m)) ASSERT_NEAR(xi, 1.0, 1e-8);
  // A restricted solve: frame 1 free, frames 0 and 2 held at 1.
  std::vector<std::uint32_t> free(V);
  std::iota(free.begin(), free.end(), std::uint32_t(V));
  meshseq_system restricted = meshseq::Factor::default_system();
  restricted.alpha = 1.0;
  restricted.free = free.data();
  restricted.n_free = free.size();
  const meshseq::Factor part(lap, restricted);
  std::vector<double> rhs(m.begin() + long(V), m.begin() + long(2 * V));
  ASSERT_EQ(meshseq_factor_held_rhs(part.get(), ones.data(), rhs.data(), 1), MESHSEQ_OK);
  for (const double xi : part.solve(rhs)) ASSERT_NEAR(xi, 1.0, 1e-8);

  // A space-time session: key frame 1 lifts the lowest vertices, 2 iterations.
  const Edit edit = limb_lift(f1);
  meshseq_arap_options opts = meshseq::Arap::default_options();
  opts.max_iterations = 2;
  opts.tolerance = 1e-300;  // exactly 2 iterations
  opts.objective_tolerance = -1.0;
  meshseq::Arap session(seq, opts);
  session.set_window(0, 2);
  session.add_key_frame_handles(1, edit.handles, edit.targets);
  // The callback runs after the initial guess (iteration 0) and after each
  // iteration, like the history: first of the key frame's static edit, then
  // of the space-time iteration.
  std::vector<std::size_t> seen;
  const meshseq_arap_stats stats = session.deform(
      [](void* ud, const meshseq_arap_progress* p) -> std::int32_t {
        static_cast<std::vector<std::size_t>*>(ud)->push_back(p->iteration);
        return 0;
      },
      &seen);
  EXPECT_EQ(stats.iterations, 2u);
  EXPECT_EQ(seen, (std::vector<std::size_t>{0, 1, 2, 0, 1, 2}));
  EXPECT_EQ(stats.key_frame_iterations, 2u);
  const std::vector<double> result = session.positions();
  ASSERT_EQ(result.size(), n * 3);
  for (const double c : result) ASSERT_TRUE(std::isfinite(c));
  EXPECT_EQ(session.history().first.size(), 3u);
  // Moving the targets reuses both factorisations.
  std::vector<double> moved_targets = edit.targets;
  for (std::size_t i = 1; i < moved_targets.size(); i += 3) moved_targets[i] += 0.01;
  session.set_key_frame_targets(1, moved_targets);
  const meshseq_arap_stats moved_stats = session.deform();
  EXPECT_EQ(moved_stats.factor_seconds, 0.0);
  EXPECT_THROW(session.set_key_frame_targets(0, moved_targets), meshseq::Error);
  // Back to the first targets, cold (reset): the first result, bit for bit.
  session.set_key_frame_targets(1, edit.targets);
  session.reset();
  const meshseq_arap_stats again = session.deform();
  EXPECT_EQ(session.positions(), result);
  EXPECT_EQ(again.iterations, 2u);
  // A cancelled run keeps the previous result and names the cancellation.
  meshseq::Arap moved_session = std::move(session);
  moved_session.add_key_frame_positions(1, {result.data() + 3 * V, 3 * V});
  try {
    moved_session.deform([](void*, const meshseq_arap_progress*) -> std::int32_t { return 1; });
    ADD_FAILURE() << "a cancelling callback must cancel";
  } catch (const meshseq::Error& e) {
    EXPECT_EQ(e.status(), MESHSEQ_ERR_CANCELLED);
  }
  EXPECT_EQ(moved_session.positions(), result);
  moved_session.reset();
  std::vector<double> rest_all = f0.positions;
  rest_all.insert(rest_all.end(), f1.positions.begin(), f1.positions.end());
  rest_all.insert(rest_all.end(), f2.positions.begin(), f2.positions.end());
  EXPECT_EQ(moved_session.positions(), rest_all);

  // Static deform, and a handle out of range (named, nothing written).
  const std::vector<double> edited = meshseq::static_deform(seq, 1, {}, edit.handles, edit.targets);
  ASSERT_EQ(edited.size(), 3 * V);
  std::vector<double> out(3 * V, -7.0);
  const std::uint32_t bad = std::uint32_t(V);
  const double target[3] = {0, 0, 0};
  EXPECT_EQ(meshseq_arap_static_deform_f64(seq.get(), 1, nullptr, 0, &bad, target, 1, nullptr,
                                           out.data(), out.size(), nullptr),
            MESHSEQ_ERR_INVALID_ARGUMENT);
  EXPECT_NE(std::string(meshseq_last_error_message()).find(std::to_string(V)), std::string::npos)
      << meshseq_last_error_message();
  for (const double c : out) ASSERT_EQ(c, -7.0);
}
