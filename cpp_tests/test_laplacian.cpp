// The 3D+t operator through the C++ wrapper against per-frame cotangent
// Laplacians computed twice independently (CGAL Weights, and by hand over
// OpenMesh half-edges): SPEC §4.1 items 1, 2 and 4, and the exports.
//
// Error = max |x - ref| / max |ref| unless stated otherwise. Measured values
// are printed as "[ measured ]" lines (run the binary to see them).
#include "test_support_data.hpp"

#include <Eigen/Sparse>

#include <cstdio>
#include <cstring>
#include <map>
#include <random>

using meshseq_ref::CotanReference;
using meshseq_test::bending_tube;
using meshseq_test::make_sequence;
using meshseq_test::max_abs;
using meshseq_test::read_frame;
using meshseq_test::TriangleMesh;

namespace {

constexpr double kRefAgreement = 1e-12;  // CGAL vs OpenMesh reference
constexpr double kExact = 1e-12;         // "exactly, to rounding" (SPEC §4.1: <= 6.9e-13 measured)

const char* const kSequences[] = {"elastic-cow", "samba", "horse-gallop"};

// Both references of one frame; they must agree (edges exactly, weights and
// areas to kRefAgreement relative to their maxima) before either is used.
CotanReference checked_reference(const TriangleMesh& mesh, const std::string& what) {
  const CotanReference cgal = meshseq_ref::cotan_reference_cgal(mesh);
  const CotanReference om = meshseq_ref::cotan_reference_openmesh(mesh);
  EXPECT_EQ(cgal.edges, om.edges) << what;
  double dw = 0, da = 0;
  for (std::size_t e = 0; e < cgal.weights.size() && e < om.weights.size(); ++e) {
    dw = std::max(dw, std::abs(cgal.weights[e] - om.weights[e]));
  }
  for (std::size_t i = 0; i < cgal.areas.size() && i < om.areas.size(); ++i) {
    da = std::max(da, std::abs(cgal.areas[i] - om.areas[i]));
  }
  dw /= max_abs(cgal.weights);
  da /= max_abs(cgal.areas);
  std::printf("[ measured ] reference %s: CGAL vs OpenMesh weights %.2e, areas %.2e\n",
              what.c_str(), dw, da);
  EXPECT_LE(dw, kRefAgreement) << what;
  EXPECT_LE(da, kRefAgreement) << what;
  return cgal;
}

// C_ij / sqrt(A_i A_j) for every edge, keyed by (i, j) with i < j.
std::map<std::pair<std::uint32_t, std::uint32_t>, double> normalised_offdiagonals(
    const CotanReference& ref) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, double> out;
  for (std::size_t e = 0; e < ref.weights.size(); ++e) {
    const std::uint32_t i = ref.edges[2 * e], j = ref.edges[2 * e + 1];
    out[{i, j}] = ref.weights[e] / std::sqrt(ref.areas[i] * ref.areas[j]);
  }
  return out;
}

// Error of the off-diagonal entries of L^(k) against the reference
// A^-1/2 C A^-1/2 (every stored off-diagonal must be an edge of it).
double block_error(const meshseq::Laplacian& lap, std::size_t k,
                   const std::map<std::pair<std::uint32_t, std::uint32_t>, double>& ref) {
  const meshseq::SparseMatrix b = lap.spatial_block(k);
  double worst = 0, scale = 0;
  std::size_t n_off = 0;
  for (const auto& kv : ref) scale = std::max(scale, std::abs(kv.second));
  for (std::size_t i = 0; i < b.n; ++i) {
    for (std::size_t p = b.indptr[i]; p < b.indptr[i + 1]; ++p) {
      const std::uint32_t j = b.indices[p];
      if (j == i) continue;
      ++n_off;
      const auto it = ref.find({std::min<std::uint32_t>(i, j), std::max<std::uint32_t>(i, j)});
      if (it == ref.end()) {
        ADD_FAILURE() << "L^(" << k << ") has entry (" << i << "," << j << ") not on an edge";
        return 1.0;
      }
      worst = std::max(worst, std::abs(b.values[p] - it->second));
    }
  }
  EXPECT_EQ(n_off, 2 * ref.size()) << "L^(" << k << ") off-diagonal count";
  return worst / scale;
}

meshseq_laplacian_options options(double beta) {
  meshseq_laplacian_options o = meshseq::Laplacian::default_options();
  o.beta = beta;
  return o;
}

// Frame 0 of a shared sequence or of the tube.
TriangleMesh first_frame(const std::string& data, const std::string& name) {
  return name == "tube" ? bending_tube(0.0) : read_frame(data, name, 0);
}

}  // namespace

// CGAL 5.5's convention, numerically: cotangent_weight(t, r, p, q) for the
// edge (q, r) with opposite vertices t and p is 2 (cot t + cot p).
TEST(Reference, CgalCotangentWeightConvention) {
  // Right isosceles triangles on both sides of (0,0,0)-(1,0,0): both
  // opposite angles are 45 degrees, cot = 1.
  EXPECT_NEAR(meshseq_ref::cgal_cotangent_weight({0, 1, 0}, {1, 0, 0}, {1, -1, 0}, {0, 0, 0}),
              4.0, 1e-15);
  // One right angle (cot 0) and one 45 degrees: 2 (0 + 1).
  EXPECT_NEAR(meshseq_ref::cgal_cotangent_weight({0, 1, 0}, {1, 0, 0}, {0.5, -0.5, 0}, {0, 0, 0}),
              2.0, 1e-15);
  // 3-4-5 right triangles: the angle at (0, +-3, 0) opposite the leg of
  // length 4 has cot 3/4, so the weight is 2 (3/4 + 3/4) = 3.
  EXPECT_NEAR(meshseq_ref::cgal_cotangent_weight({0, 3, 0}, {4, 0, 0}, {0, -3, 0}, {0, 0, 0}),
              3.0, 1e-15);
  // A boundary edge passes its one opposite vertex twice: 4 cot t.
  EXPECT_NEAR(meshseq_ref::cgal_cotangent_weight({0, 3, 0}, {4, 0, 0}, {0, 3, 0}, {0, 0, 0}),
              3.0, 1e-15);
  // The reference divides by 4 (interior) and 8 (boundary): on the single
  // 3-4-5 triangle (boundary everywhere) C = cot/2 and A_i = area/3 = 2.
  TriangleMesh tri;
  tri.positions = {0, 0, 0, 4, 0, 0, 0, 3, 0};
  tri.triangles = {0, 1, 2};
  for (const CotanReference& r : {meshseq_ref::cotan_reference_cgal(tri),
                                  meshseq_ref::cotan_reference_openmesh(tri)}) {
    ASSERT_EQ(r.edges, (std::vector<std::uint32_t>{0, 1, 0, 2, 1, 2}));
    EXPECT_NEAR(r.weights[0], 0.5 * 3.0 / 4.0, 1e-15);  // (0,1): angle at (0,3,0)
    EXPECT_NEAR(r.weights[1], 0.5 * 4.0 / 3.0, 1e-15);  // (0,2): angle at (4,0,0)
    EXPECT_NEAR(r.weights[2], 0.0, 1e-15);              // (1,2): the right angle
    for (const double a : r.areas) EXPECT_NEAR(a, 2.0, 1e-15);
  }
}

class PerSequence : public ::testing::TestWithParam<std::string> {};

// SPEC §4.1 item 1: K = 4 copies of frame 0 with uneven times; at every beta
// m, w, wt are the stated multiples of A and C, and the off-diagonal entries
// of every L^(k) are those of A^-1/2 C A^-1/2.
TEST_P(PerSequence, StaticSequenceMatchesTheCotangentLaplacian) {
  const std::string name = GetParam();
  std::string data;
  if (name != "tube") {
    MESHSEQ_REQUIRE_SEQUENCE(d, name);
    data = d;
  }
  const TriangleMesh f0 = first_frame(data, name);
  const CotanReference ref = checked_reference(f0, name + " frame 0");
  const auto offdiag = normalised_offdiagonals(ref);
  const std::vector<double> times = {0.0, 0.5, 1.75, 2.0};
  const std::size_t K = times.size(), V = f0.n_vertices(), E = ref.weights.size();
  const meshseq::Sequence seq = make_sequence({&f0, &f0, &f0, &f0}, times);
  ASSERT_EQ(seq.edges(), ref.edges);
  const auto dt = [&](long k) { return k < 0 || k + 1 >= long(K) ? 0.0 : times[k + 1] - times[k]; };
  for (const double beta : {1e-4, 1.0, 1e4}) {
    SCOPED_TRACE("beta " + std::to_string(beta));
    const meshseq::Laplacian lap(seq, options(beta));
    const std::vector<double> m = lap.mass(), w = lap.spatial_weights(E), wt = lap.temporal_weights();
    std::vector<double> m_ref(V * K), w_ref(E * K), wt_ref(V * (K - 1));
    const double sb = std::sqrt(beta);
    for (std::size_t k = 0; k < K; ++k) {
      const double half = (dt(long(k) - 1) + dt(long(k))) / 2;
      for (std::size_t i = 0; i < V; ++i) m_ref[k * V + i] = sb * ref.areas[i] * half;
      for (std::size_t e = 0; e < E; ++e) w_ref[k * E + e] = sb * ref.weights[e] * half;
      if (k + 1 < K) {
        for (std::size_t i = 0; i < V; ++i) wt_ref[k * V + i] = ref.areas[i] / (sb * dt(long(k)));
      }
    }
    const auto err = [](const std::vector<double>& x, const std::vector<double>& r) {
      double d = 0;
      for (std::size_t i = 0; i < r.size(); ++i) d = std::max(d, std::abs(x[i] - r[i]));
      return d / max_abs(r);
    };
    const double em = err(m, m_ref), ew = err(w, w_ref), ewt = err(wt, wt_ref);
    double el = 0;
    for (std::size_t k = 0; k < K; ++k) el = std::max(el, block_error(lap, k, offdiag));
    std::printf("[ measured ] static %s beta %g: m %.2e, w %.2e, wt %.2e, L^(k) off-diagonal %.2e\n",
                name.c_str(), beta, em, ew, ewt, el);
    EXPECT_LE(em, kExact);
    EXPECT_LE(ew, kExact);
    EXPECT_LE(ewt, kExact);
    EXPECT_LE(el, kExact);
  }
}

// SPEC §4.1 item 2: D^(k) decays like 1/beta; per vertex and interval, the
// log-log slope between beta 1e7 and 1e8 is -1 within 1e-6 (frames 0..2).
TEST_P(PerSequence, TemporalBlocksDecayLikeOneOverBeta) {
  const std::string name = GetParam();
  std::vector<TriangleMesh> frames;
  if (name == "tube") {
    for (int k = 0; k < 3; ++k) frames.push_back(bending_tube(0.5 * k));
  } else {
    MESHSEQ_REQUIRE_SEQUENCE(data, name);
    for (int k = 0; k < 3; ++k) frames.push_back(read_frame(data, name, k));
  }
  const meshseq::Sequence seq = make_sequence({&frames[0], &frames[1], &frames[2]});
  const meshseq::Laplacian lo(seq, options(1e7)), hi(seq, options(1e8));
  double worst = 0;
  for (std::size_t k = 0; k < 2; ++k) {
    const std::vector<double> a = lo.temporal_block(k), b = hi.temporal_block(k);
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_GT(a[i], 0.0);
      ASSERT_GT(b[i], 0.0);
      worst = std::max(worst, std::abs(std::log10(b[i] / a[i]) + 1.0));
    }
  }
  std::printf("[ measured ] %s: max |slope + 1| of D^(k) between beta 1e7 and 1e8: %.2e\n",
              name.c_str(), worst);
  EXPECT_LE(worst, 1e-6);
}

// SPEC §4.1 item 4 and the exports: W exactly symmetric with zero row sums,
// its off-diagonal entries are w and wt; L = M^-1/2 W M^-1/2, Delta_u =
// M^-1 W; CSR, CSC and borrowed views describe the same matrices; spatial
// and temporal blocks are the blocks of L; apply agrees with an Eigen
// sparse product. Frames 0..3, beta 1 and 1e4.
TEST_P(PerSequence, StiffnessExportsAndApply) {
  const std::string name = GetParam();
  std::vector<TriangleMesh> frames;
  if (name == "tube") {
    for (int k = 0; k < 4; ++k) frames.push_back(bending_tube(0.5 * k));
  } else {
    MESHSEQ_REQUIRE_SEQUENCE(data, name);
    for (int k = 0; k < 4; ++k) frames.push_back(read_frame(data, name, k));
  }
  const meshseq::Sequence seq = make_sequence({&frames[0], &frames[1], &frames[2], &frames[3]});
  const auto counts = seq.counts();
  const std::size_t V = counts.vertices, K = 4, E = counts.edges, n = V * K;
  const std::vector<std::uint32_t> edges = seq.edges();
  using Sp = Eigen::SparseMatrix<double, Eigen::RowMajor, long>;
  const auto to_eigen = [n](const meshseq::SparseMatrix& a, bool csc) {
    std::vector<Eigen::Triplet<double, long>> t;
    t.reserve(a.values.size());
    for (std::size_t o = 0; o < n; ++o) {
      for (std::size_t p = a.indptr[o]; p < a.indptr[o + 1]; ++p) {
        const long r = csc ? long(a.indices[p]) : long(o), c = csc ? long(o) : long(a.indices[p]);
        t.emplace_back(r, c, a.values[p]);
      }
    }
    Sp s(static_cast<long>(n), static_cast<long>(n));
    s.setFromTriplets(t.begin(), t.end());
    return s;
  };
  const auto max_abs_sp = [](const Sp& s) {
    double m = 0;
    for (long r = 0; r < s.outerSize(); ++r)
      for (Sp::InnerIterator it(s, r); it; ++it) m = std::max(m, std::abs(it.value()));
    return m;
  };
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (const double beta : {1.0, 1e4}) {
    SCOPED_TRACE("beta " + std::to_string(beta));
    const meshseq::Laplacian lap(seq, options(beta));
    ASSERT_EQ(lap.nnz(), V * K + 2 * E * K + 2 * V * (K - 1));
    ASSERT_EQ(lap.block_nnz(), V + 2 * E);
    const std::vector<double> m = lap.mass(), w = lap.spatial_weights(E), wt = lap.temporal_weights();
    for (const double x : m) ASSERT_GT(x, 0.0);

    std::map<std::uint32_t, Sp> csr;
    for (const std::uint32_t which :
         {MESHSEQ_MATRIX_STIFFNESS, MESHSEQ_MATRIX_SYMMETRIC, MESHSEQ_MATRIX_UNSYMMETRIC}) {
      SCOPED_TRACE("matrix " + std::to_string(which));
      const meshseq::SparseMatrix r = lap.matrix(which, MESHSEQ_FORMAT_CSR);
      const meshseq::SparseMatrix c = lap.matrix(which, MESHSEQ_FORMAT_CSC);
      // Sorted indices in every row / column.
      for (const meshseq::SparseMatrix* a : {&r, &c}) {
        ASSERT_EQ(a->indptr[0], 0u);
        ASSERT_EQ(a->indptr[n], lap.nnz());
        for (std::size_t o = 0; o < n; ++o)
          for (std::size_t p = a->indptr[o] + 1; p < a->indptr[o + 1]; ++p)
            ASSERT_LT(a->indices[p - 1], a->indices[p]) << "outer " << o;
      }
      // The borrowed views hold the same arrays.
      for (const std::uint32_t format : {MESHSEQ_FORMAT_CSR, MESHSEQ_FORMAT_CSC}) {
        const meshseq::SparseMatrix& a = format == MESHSEQ_FORMAT_CSR ? r : c;
        const meshseq_sparse_view v = lap.view(which, format);
        ASSERT_EQ(v.n, n);
        ASSERT_EQ(v.nnz, a.values.size());
        EXPECT_EQ(0, std::memcmp(v.indptr, a.indptr.data(), (n + 1) * sizeof(std::size_t)));
        EXPECT_EQ(0, std::memcmp(v.indices, a.indices.data(), v.nnz * sizeof(std::uint32_t)));
        EXPECT_EQ(0, std::memcmp(v.values, a.values.data(), v.nnz * sizeof(double)));
      }
      const Sp a = to_eigen(r, false), b = to_eigen(c, true);
      EXPECT_EQ(max_abs_sp(Sp(a - b)), 0.0) << "CSR and CSC differ";
      csr[which] = a;

      // apply() against the Eigen product, 3 columns; error relative to
      // max_i sum_j |A_ij x_j| (the size of the rounding of a row's sum).
      const std::size_t nrhs = 3;
      std::vector<double> x(n * nrhs);
      for (double& xi : x) xi = uni(rng);
      const std::vector<double> y = lap.apply(which, x, nrhs);
      const Eigen::Map<const Eigen::MatrixXd> X(x.data(), long(n), long(nrhs));
      const Eigen::MatrixXd Y = a * X;
      const Eigen::MatrixXd scale = Sp(a.cwiseAbs()) * X.cwiseAbs();
      const Eigen::Map<const Eigen::MatrixXd> Yg(y.data(), long(n), long(nrhs));
      const double e = (Yg - Y).cwiseAbs().maxCoeff() / scale.maxCoeff();
      std::printf("[ measured ] %s beta %g matrix %u: apply vs Eigen %.2e\n", name.c_str(), beta,
                  which, e);
      EXPECT_LE(e, 1e-14);
    }
    const Sp& W = csr[MESHSEQ_MATRIX_STIFFNESS];
    EXPECT_EQ(max_abs_sp(Sp(W - Sp(W.transpose()))), 0.0) << "W is not exactly symmetric";
    double worst_row = 0;
    for (long row = 0; row < W.outerSize(); ++row) {
      double s = 0, sa = 0;
      for (Sp::InnerIterator it(W, row); it; ++it) {
        s += it.value();
        sa += std::abs(it.value());
      }
      worst_row = std::max(worst_row, std::abs(s) / sa);
    }
    std::printf("[ measured ] %s beta %g: max |row sum| / sum |row| of W: %.2e\n", name.c_str(),
                beta, worst_row);
    EXPECT_LE(worst_row, 1e-13);
    // Off-diagonal entries of W are the weights.
    for (std::size_t k = 0; k < K; ++k) {
      for (std::size_t e = 0; e < E; ++e) {
        const long i = long(k * V + edges[2 * e]), j = long(k * V + edges[2 * e + 1]);
        ASSERT_EQ(W.coeff(i, j), w[k * E + e]) << "frame " << k << " edge " << e;
      }
      if (k + 1 < K) {
        for (std::size_t i = 0; i < V; ++i) {
          ASSERT_EQ(W.coeff(long(k * V + i), long((k + 1) * V + i)), wt[k * V + i]);
        }
      }
    }
    // L and Delta_u from W and m, entry by entry (relative 1e-14).
    const Sp& L = csr[MESHSEQ_MATRIX_SYMMETRIC];
    const Sp& Du = csr[MESHSEQ_MATRIX_UNSYMMETRIC];
    double el = 0, ed = 0;
    for (long row = 0; row < W.outerSize(); ++row) {
      for (Sp::InnerIterator it(W, row); it; ++it) {
        const long col = it.col();
        if (it.value() == 0.0) continue;
        const double lr = it.value() / std::sqrt(m[row] * m[col]);
        const double dr = it.value() / m[row];
        el = std::max(el, std::abs(L.coeff(row, col) - lr) / std::abs(lr));
        ed = std::max(ed, std::abs(Du.coeff(row, col) - dr) / std::abs(dr));
      }
    }
    std::printf("[ measured ] %s beta %g: L vs M^-1/2 W M^-1/2 %.2e, Delta_u vs M^-1 W %.2e "
                "(entrywise relative)\n", name.c_str(), beta, el, ed);
    EXPECT_LE(el, 1e-14);
    EXPECT_LE(ed, 1e-14);
    // Blocks are the blocks of L, exactly.
    for (std::size_t k = 0; k < K; ++k) {
      const meshseq::SparseMatrix b = lap.spatial_block(k);
      for (std::size_t i = 0; i < V; ++i)
        for (std::size_t p = b.indptr[i]; p < b.indptr[i + 1]; ++p)
          ASSERT_EQ(b.values[p], L.coeff(long(k * V + i), long(k * V + b.indices[p])))
              << "L^(" << k << ") (" << i << "," << b.indices[p] << ")";
      if (k + 1 < K) {
        const std::vector<double> d = lap.temporal_block(k);
        for (std::size_t i = 0; i < V; ++i)
          ASSERT_EQ(d[i], L.coeff(long(k * V + i), long((k + 1) * V + i))) << "D^(" << k << ")";
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Sequences, PerSequence,
                         ::testing::Values("elastic-cow", "samba", "horse-gallop", "tube"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string s = p.param;
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

class RealSequence : public ::testing::TestWithParam<std::string> {};

// SPEC §4.1 item 2, held frames: frames (k-2, k, k, k, k+2) of a real
// sequence; the off-diagonal entries of L^(2) equal those of frame k's own
// A^-1/2 C A^-1/2 at every beta.
TEST_P(RealSequence, HeldFramesGiveTheFramesLaplacian) {
  const std::string name = GetParam();
  MESHSEQ_REQUIRE_SEQUENCE(data, name);
  const int k = 10;
  const TriangleMesh before = read_frame(data, name, k - 2), mid = read_frame(data, name, k),
                     after = read_frame(data, name, k + 2);
  const CotanReference ref = checked_reference(mid, name + " frame " + std::to_string(k));
  const auto offdiag = normalised_offdiagonals(ref);
  const meshseq::Sequence seq = make_sequence({&before, &mid, &mid, &mid, &after});
  for (const double beta : {1e-4, 1e-2, 1.0, 1e2, 1e4, 1e8}) {
    const meshseq::Laplacian lap(seq, options(beta));
    const double e = block_error(lap, 2, offdiag);
    std::printf("[ measured ] held %s frame %d beta %g: L^(k) off-diagonal %.2e\n", name.c_str(),
                k, beta, e);
    EXPECT_LE(e, kExact) << "beta " << beta;
  }
}

INSTANTIATE_TEST_SUITE_P(Sequences, RealSequence,
                         ::testing::Values("elastic-cow", "samba", "horse-gallop"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string s = p.param;
                           std::replace(s.begin(), s.end(), '-', '_');
                           return s;
                         });

// SPEC §4.1 item 2, refinement: coarse tube frames P0, P1, P2 at t = 0, 0.5,
// 1 refined r times by inserting linearly interpolated frames (spacing
// 2^-r of the coarse one). L^(k) at the original frame P1 depends only on
// its two adjacent intervals, so the refined sequence's block equals that of
// the 3 frames (P1 + 2^-r (P0 - P1), P1, P1 + 2^-r (P2 - P1)) at times
// (-2^-r/2, 0, 2^-r/2). At beta 1e8 its distance from P1's cotangent
// Laplacian shrinks to first order: observed order log2(err_r / err_r+1)
// within 0.05 of 1 at the two finest levels, errors decreasing.
TEST(Refinement, TubeOriginalFrameConvergesToFirstOrder) {
  const TriangleMesh p0 = bending_tube(0.0), p1 = bending_tube(0.5), p2 = bending_tube(1.0);
  const CotanReference ref = checked_reference(p1, "tube t=0.5");
  const auto offdiag = normalised_offdiagonals(ref);
  std::vector<double> errors;
  const int levels = 8;
  for (int r = 0; r < levels; ++r) {
    const double s = std::ldexp(1.0, -r);
    TriangleMesh before = p1, after = p1;
    for (std::size_t c = 0; c < p1.positions.size(); ++c) {
      before.positions[c] = p1.positions[c] + s * (p0.positions[c] - p1.positions[c]);
      after.positions[c] = p1.positions[c] + s * (p2.positions[c] - p1.positions[c]);
    }
    const meshseq::Sequence seq = make_sequence({&before, &p1, &after}, {-0.5 * s, 0.0, 0.5 * s});
    const meshseq::Laplacian lap(seq, options(1e8));
    errors.push_back(block_error(lap, 1, offdiag));
  }
  std::vector<double> orders;
  for (int r = 0; r + 1 < levels; ++r) orders.push_back(std::log2(errors[r] / errors[r + 1]));
  for (int r = 0; r < levels; ++r) {
    std::printf("[ measured ] refinement level %d: error %.3e%s", r, errors[r],
                r + 1 < levels ? "" : "\n");
    if (r + 1 < levels) std::printf(", order %.4f\n", orders[r]);
  }
  for (int r = 0; r + 1 < levels; ++r) EXPECT_LT(errors[r + 1], errors[r]) << "level " << r;
  EXPECT_NEAR(orders[levels - 2], 1.0, 0.05);
  EXPECT_NEAR(orders[levels - 3], 1.0, 0.05);
}

// The Gaussian temporal weighting (Le Naour et al. 2013) through the wrapper:
// the band of radius 2 is reported, its weights are exp(-d^2 / (2 sigma^2))
// offset by offset, and L = W (mass 1) couples frames d = 1, 2 apart.
TEST(Weighting, GaussianBandThroughTheWrapper) {
  const TriangleMesh f0 = bending_tube(0.0), f1 = bending_tube(0.3), f2 = bending_tube(0.6),
                     f3 = bending_tube(1.0);
  const meshseq::Sequence seq = make_sequence({&f0, &f1, &f2, &f3}, {0.0, 1.0, 2.0, 3.0});
  meshseq_laplacian_options o = meshseq::Laplacian::default_options();
  EXPECT_EQ(o.weighting, MESHSEQ_WEIGHTING_DEC);
  EXPECT_EQ(o.gaussian_sigma, 1.0);
  EXPECT_EQ(o.gaussian_radius, 2u);
  o.weighting = MESHSEQ_WEIGHTING_UNIFORM_GAUSSIAN_TIME;
  o.gaussian_sigma = 0.75;
  const meshseq::Laplacian lap(seq, o);
  const std::size_t V = lap.vertices(), K = lap.frames();
  ASSERT_EQ(lap.band_radius(), 2u);
  const std::vector<double> wt = lap.temporal_weights();
  ASSERT_EQ(wt.size(), V * ((K - 1) + (K - 2)));
  const auto gauss = [](double d) { return std::exp(-d * d / (2 * 0.75 * 0.75)); };
  for (std::size_t p = 0; p < wt.size(); ++p) EXPECT_EQ(wt[p], gauss(p < V * (K - 1) ? 1 : 2));
  for (const double m : lap.mass()) EXPECT_EQ(m, 1.0);
  for (std::size_t k = 0; k + 2 < K; ++k) {
    for (const double x : lap.temporal_band_block(k, 2)) EXPECT_EQ(x, gauss(2));
    for (const double x : lap.temporal_block(k)) EXPECT_EQ(x, gauss(1));
  }
  EXPECT_THROW(lap.temporal_band_block(0, 3), meshseq::Error);
  o.gaussian_radius = 0;
  EXPECT_THROW(
      {
        const meshseq::Laplacian bad(seq, o);
        (void)bad;
      },
      meshseq::Error);
}

TEST(Spectrum, PairsAreMOrthonormalAndFilteringProjects) {
  const TriangleMesh f0 = bending_tube(0.0), f1 = bending_tube(0.3), f2 = bending_tube(0.6),
                     f3 = bending_tube(1.0);
  const meshseq::Sequence seq = make_sequence({&f0, &f1, &f2, &f3}, {0.0, 1.0, 2.0, 3.0});
  const meshseq::Laplacian lap(seq);
  meshseq_spectrum_options o = meshseq::Spectrum::default_options();
  EXPECT_EQ(o.tolerance, 1e-10);
  o.k = 6;
  meshseq_spectrum_stats stats;
  std::memset(&stats, 0, sizeof stats);
  stats.struct_size = sizeof stats;
  const meshseq::Spectrum sp(lap, &o, nullptr, nullptr, &stats);
  EXPECT_LE(stats.max_residual, 1e-10);
  EXPECT_EQ(stats.kernel_dimension, 1u);
  const std::size_t n = sp.n(), k = sp.k();
  ASSERT_EQ(k, 6u);
  const std::vector<double> lambda = sp.eigenvalues(), phi = sp.eigenvectors(), m = lap.mass();
  EXPECT_LE(std::abs(lambda[0]), 1e-10 * stats.lambda_bound);
  for (std::size_t i = 1; i < k; ++i) EXPECT_LE(lambda[i - 1], lambda[i]);
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = 0; j < k; ++j) {
      double g = 0;
      for (std::size_t u = 0; u < n; ++u) g += phi[i * n + u] * m[u] * phi[j * n + u];
      EXPECT_NEAR(g, i == j ? 1.0 : 0.0, 1e-10);
    }
  // Unit gain: the M-orthogonal projection, so filtering twice changes nothing.
  std::vector<double> x(n);
  for (std::size_t u = 0; u < n; ++u) x[u] = std::sin(0.37 * static_cast<double>(u));
  const std::vector<double> ones(k, 1.0);
  const std::vector<double> y = sp.filter(x, ones), y2 = sp.filter(y, ones);
  for (std::size_t u = 0; u < n; ++u) EXPECT_NEAR(y2[u], y[u], 1e-12);
  const std::vector<double> back = sp.reconstruct(sp.coefficients(x));
  for (std::size_t u = 0; u < n; ++u) EXPECT_NEAR(back[u], y[u], 1e-12);
  o.sigma = 1.0;
  EXPECT_THROW(
      {
        const meshseq::Spectrum bad(lap, &o);
        (void)bad;
      },
      meshseq::Error);
}

TEST(Smoothing, HeldFramesStayAndBadOptionsThrow) {
  const TriangleMesh f0 = bending_tube(0.0), f1 = bending_tube(0.3), f2 = bending_tube(0.6),
                     f3 = bending_tube(1.0);
  const meshseq::Sequence seq = make_sequence({&f0, &f1, &f2, &f3}, {0.0, 1.0, 2.0, 3.0});
  meshseq_smoothing_options o = meshseq::Sequence::default_smoothing_options();
  EXPECT_EQ(o.iterations, 1u);
  EXPECT_EQ(o.strength, 1.0);
  o.strength = 0.5;
  const std::vector<std::uint32_t> frames = {2};
  const meshseq::Sequence out = seq.smoothed(o, {}, frames);
  EXPECT_EQ(out.frame_positions(2), seq.frame_positions(2));
  EXPECT_NE(out.frame_positions(1), seq.frame_positions(1));
  // A callback that cancels at the first report: the call throws CANCELLED.
  o.iterations = 2;
  std::vector<std::size_t> seen;
  auto stop = [](void *user, const meshseq_smoothing_progress *p) -> int {
    static_cast<std::vector<std::size_t> *>(user)->push_back(p->steps_done);
    return 1;
  };
  try {
    const meshseq::Sequence cancelled = seq.smoothed(o, {}, {}, stop, &seen);
    (void)cancelled;
    ADD_FAILURE() << "a cancelled smoothing returned a sequence";
  } catch (const meshseq::Error &e) {
    EXPECT_EQ(e.status(), MESHSEQ_ERR_CANCELLED);
  }
  EXPECT_EQ(seen, std::vector<std::size_t>{0});
  o.strength = -1.0;
  EXPECT_THROW(
      {
        const meshseq::Sequence bad = seq.smoothed(o);
        (void)bad;
      },
      meshseq::Error);
}
