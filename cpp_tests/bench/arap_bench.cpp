// ARAP benchmark baselines (not a test; built with -DMESHSEQ_BENCH=ON, run
// by benches/run_arap_bench.sh). On a window of K frames of a shared
// sequence it times
//   (a) one space-time ARAP iteration through the C API: sessions run with
//       max_iterations 1 and 11 (tolerance 1e-300, so exactly that many);
//       per iteration = (wall(11) - wall(1)) / 10, factorisation and
//       key-frame edits excluded (their own stats are subtracted);
//   (b) CGAL's static ARAP (Surface_mesh_deformation, ORIGINAL_ARAP, its
//       default Eigen SparseLU and its own weights) on each of the K frames
//       separately, N iterations each: deform() time / N, summed over frames;
//   (c) a libigl-style static ARAP per frame: clamped cotangent weights,
//       handles eliminated (hard constraints), Eigen SimplicialLLT factorised
//       once, then per iteration a local step (3x3 JacobiSVD) and three
//       solves, one column at a time; per iteration, summed over frames.
// Prints medians over the repeats and the ratios ours / baseline.
//
// Usage: arap_bench [data_dir] [sequence] [k0] [k1] [repeats]
//   defaults: $MESHSEQ_DATA_DIR or ../shared/data, samba, 6, 14, 5
#include "reference/reference.hpp"

#include <meshseq.hpp>

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
using meshseq_ref::TriangleMesh;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string frame_path(const std::string& dir, int k) {
  char name[32];
  std::snprintf(name, sizeof name, "/frame-%03d.obj", k);
  return dir + name;
}

double diagonal(const std::vector<double>& p) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < p.size(); ++i) {
    lo[i % 3] = std::min(lo[i % 3], p[i]);
    hi[i % 3] = std::max(hi[i % 3], p[i]);
  }
  double d = 0;
  for (int c = 0; c < 3; ++c) d += (hi[c] - lo[c]) * (hi[c] - lo[c]);
  return std::sqrt(d);
}

// The edit of the tests (test_arap.cpp): the lowest vertex's neighbourhood
// (6% of the diagonal) lifted by (0.02, 0.08, 0.03) x diagonal, the
// vertices within 30% of the diagonal of the farthest vertex fixed. The
// handle set is chosen on `key` and applied to every frame (targets: that
// frame's rest plus the lift, or its rest for the fixed part).
struct Edit {
  std::vector<std::uint32_t> handles;
  std::vector<bool> moved;
};
Edit limb_lift(const TriangleMesh& key) {
  const std::vector<double>& p = key.positions;
  const std::size_t V = key.n_vertices();
  const double diag = diagonal(p);
  const auto d2 = [&](std::size_t i, std::size_t j) {
    double d = 0;
    for (int c = 0; c < 3; ++c) d += (p[3 * i + c] - p[3 * j + c]) * (p[3 * i + c] - p[3 * j + c]);
    return d;
  };
  std::size_t low = 0, far = 0;
  for (std::size_t i = 1; i < V; ++i)
    if (p[3 * i + 1] < p[3 * low + 1]) low = i;
  for (std::size_t i = 1; i < V; ++i)
    if (d2(i, low) > d2(far, low)) far = i;
  Edit e;
  for (std::size_t i = 0; i < V; ++i)
    if (d2(i, low) <= 0.0036 * diag * diag) {
      e.handles.push_back(std::uint32_t(i));
      e.moved.push_back(true);
    }
  for (std::size_t i = 0; i < V; ++i)
    if (d2(i, far) <= 0.09 * diag * diag && d2(i, low) > 0.0036 * diag * diag) {
      e.handles.push_back(std::uint32_t(i));
      e.moved.push_back(false);
    }
  return e;
}

std::vector<double> targets_for(const Edit& e, const TriangleMesh& frame, double diag) {
  const double lift[3] = {0.02 * diag, 0.08 * diag, 0.03 * diag};
  std::vector<double> t;
  for (std::size_t h = 0; h < e.handles.size(); ++h)
    for (int c = 0; c < 3; ++c)
      t.push_back(frame.positions[3 * e.handles[h] + c] + (e.moved[h] ? lift[c] : 0.0));
  return t;
}

// (c) libigl-style static ARAP on one frame.
struct EigenArap {
  using Sp = Eigen::SparseMatrix<double>;
  std::size_t V = 0;
  std::vector<std::uint32_t> edges;
  std::vector<double> w;                       // clamped weights per edge
  std::vector<std::vector<std::pair<std::uint32_t, double>>> nbr;  // (j, w_ij)
  std::vector<int> free_index;                 // vertex -> free row or -1
  std::vector<std::uint32_t> free_vertices;
  Sp L_fk;                                     // coupling free x known
  Eigen::SimplicialLLT<Sp> llt;
  std::vector<Eigen::Vector3d> rest, x;        // #V
  Eigen::MatrixXd known;                       // n_known x 3
  std::vector<Eigen::Matrix3d> R;
  double factor_seconds = 0;

  EigenArap(const TriangleMesh& m, const std::vector<std::uint32_t>& handles,
            const std::vector<double>& targets) {
    const auto t0 = Clock::now();
    V = m.n_vertices();
    const meshseq_ref::CotanReference ref = meshseq_ref::cotan_reference_openmesh(m);
    edges = ref.edges;
    w.resize(ref.weights.size());
    nbr.assign(V, {});
    for (std::size_t e = 0; e < w.size(); ++e) {
      w[e] = std::max(ref.weights[e], 0.0);
      nbr[edges[2 * e]].push_back({edges[2 * e + 1], w[e]});
      nbr[edges[2 * e + 1]].push_back({edges[2 * e], w[e]});
    }
    free_index.assign(V, 0);
    std::vector<int> known_index(V, -1);
    for (std::size_t h = 0; h < handles.size(); ++h) {
      free_index[handles[h]] = -1;
      known_index[handles[h]] = int(h);
    }
    for (std::size_t i = 0; i < V; ++i)
      if (free_index[i] == 0) {
        free_index[i] = int(free_vertices.size());
        free_vertices.push_back(std::uint32_t(i));
      }
    rest.resize(V);
    for (std::size_t i = 0; i < V; ++i)
      rest[i] = Eigen::Vector3d(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
    x = rest;
    known.resize(long(handles.size()), 3);
    for (std::size_t h = 0; h < handles.size(); ++h)
      for (int c = 0; c < 3; ++c) {
        known(long(h), c) = targets[3 * h + c];
        x[handles[h]](c) = targets[3 * h + c];
      }
    std::vector<Eigen::Triplet<double>> ff, fk;
    for (const std::uint32_t i : free_vertices) {
      const int r = free_index[i];
      double diag = 0;
      for (const auto& [j, wij] : nbr[i]) {
        diag += wij;
        if (free_index[j] >= 0) ff.emplace_back(r, free_index[j], -wij);
        else fk.emplace_back(r, known_index[j], -wij);
      }
      ff.emplace_back(r, r, diag);
    }
    Sp L_ff(long(free_vertices.size()), long(free_vertices.size()));
    L_ff.setFromTriplets(ff.begin(), ff.end());
    L_fk.resize(long(free_vertices.size()), long(handles.size()));
    L_fk.setFromTriplets(fk.begin(), fk.end());
    llt.compute(L_ff);
    if (llt.info() != Eigen::Success) throw std::runtime_error("SimplicialLLT failed");
    R.assign(V, Eigen::Matrix3d::Identity());
    factor_seconds = seconds_since(t0);
  }

  void global_step() {
    const long nf = long(free_vertices.size());
    Eigen::MatrixXd b(nf, 3);
    for (long r = 0; r < nf; ++r) {
      const std::uint32_t i = free_vertices[std::size_t(r)];
      Eigen::Vector3d s = Eigen::Vector3d::Zero();
      for (const auto& [j, wij] : nbr[i])
        s += 0.5 * wij * (R[i] + R[j]) * (rest[i] - rest[j]);
      b.row(r) = s.transpose();
    }
    b -= L_fk * known;
    for (int c = 0; c < 3; ++c) {  // one column at a time
      const Eigen::VectorXd col = llt.solve(b.col(c));
      for (long r = 0; r < nf; ++r) x[free_vertices[std::size_t(r)]](c) = col(r);
    }
  }

  void local_step() {
    for (std::size_t i = 0; i < V; ++i) {
      Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
      for (const auto& [j, wij] : nbr[i])
        S += wij * (rest[i] - rest[j]) * (x[i] - x[j]).transpose();
      Eigen::JacobiSVD<Eigen::Matrix3d> svd(S, Eigen::ComputeFullU | Eigen::ComputeFullV);
      Eigen::Matrix3d U = svd.matrixU();
      Eigen::Matrix3d Rot = svd.matrixV() * U.transpose();
      if (Rot.determinant() < 0) {
        U.col(2) *= -1;
        Rot = svd.matrixV() * U.transpose();
      }
      R[i] = Rot;
    }
  }
};

}  // namespace

int main(int argc, char** argv) {
  const char* env = std::getenv("MESHSEQ_DATA_DIR");
  const std::string data = argc > 1 ? argv[1] : (env ? env : "../shared/data");
  const std::string name = argc > 2 ? argv[2] : "samba";
  const int k0 = argc > 3 ? std::atoi(argv[3]) : 6, k1 = argc > 4 ? std::atoi(argv[4]) : 14;
  const int repeats = argc > 5 ? std::atoi(argv[5]) : 5;
  const int K = k1 - k0 + 1, key = K / 2;
  const unsigned N = 10;  // iterations timed per run

  std::vector<TriangleMesh> frames;
  for (int k = k0; k <= k1; ++k) frames.push_back(meshseq_ref::read_obj_plain(frame_path(data + "/" + name, k)));
  const std::size_t V = frames[0].n_vertices();
  const double diag = diagonal(frames[key].positions);
  const Edit edit = limb_lift(frames[key]);
  std::printf("arap_bench: %s frames %d..%d (K = %d, V = %zu), key frame %d, %zu handles, N = %u, "
              "%d repeats\n", name.c_str(), k0, k1, K, V, k0 + key, edit.handles.size(), N, repeats);

  std::vector<double> positions;
  for (const TriangleMesh& f : frames) positions.insert(positions.end(), f.positions.begin(), f.positions.end());
  const meshseq::Sequence seq =
      meshseq::Sequence::from_f64(V, frames[0].triangles, std::size_t(K), positions);
  const std::vector<double> key_targets = targets_for(edit, frames[key], diag);

  // (a) ours, at the default thread count and at 1 thread.
  const auto ours = [&](std::size_t threads, double& factor, double& per_iter_stats) {
    meshseq::check(meshseq_set_num_threads(threads));
    std::vector<double> per_iter, fac, st;
    for (int r = 0; r < repeats; ++r) {
      meshseq_arap_options o = meshseq::Arap::default_options();
      o.tolerance = 1e-300;
      o.max_iterations = 1;
      meshseq::Arap session(seq, o);
      session.add_key_frame_handles(std::size_t(key), edit.handles, key_targets);
      auto t = Clock::now();
      const meshseq_arap_stats s1 = session.deform();
      const double w1 = seconds_since(t) - s1.factor_seconds - s1.key_frame_seconds;
      o.max_iterations = N + 1;
      session.set_options(o);
      t = Clock::now();
      const meshseq_arap_stats s11 = session.deform();
      const double w11 = seconds_since(t) - s11.factor_seconds - s11.key_frame_seconds;
      if (s1.iterations != 1 || s11.iterations != N + 1) {
        std::fprintf(stderr, "unexpected iteration counts %zu, %zu\n", s1.iterations, s11.iterations);
        std::exit(1);
      }
      per_iter.push_back((w11 - w1) / N);
      fac.push_back(s1.factor_seconds);
      st.push_back(((s11.local_seconds + s11.global_seconds) - (s1.local_seconds + s1.global_seconds)) / N);
    }
    factor = median(fac);
    per_iter_stats = median(st);
    return median(per_iter);
  };
  std::size_t default_threads = 0;
  meshseq::check(meshseq_get_num_threads(&default_threads));
  double ours_factor = 0, ours_stats = 0, ours1_factor = 0, ours1_stats = 0;
  const double ours_iter = ours(0, ours_factor, ours_stats);
  const double ours1_iter = ours(1, ours1_factor, ours1_stats);
  meshseq::check(meshseq_set_num_threads(0));

  // (b) CGAL, K static runs.
  std::vector<double> cgal_iter, cgal_pre;
  for (int r = 0; r < repeats; ++r) {
    double it = 0, pre = 0;
    for (int k = 0; k < K; ++k) {
      const auto res = meshseq_ref::cgal_arap(frames[std::size_t(k)], edit.handles,
                                              targets_for(edit, frames[std::size_t(k)], diag), N);
      it += res.deform_seconds / N;
      pre += res.preprocess_seconds;
    }
    cgal_iter.push_back(it);
    cgal_pre.push_back(pre);
  }

  // (c) libigl-style, K static runs.
  std::vector<double> eig_iter, eig_fac;
  for (int r = 0; r < repeats; ++r) {
    double it = 0, fac = 0;
    for (int k = 0; k < K; ++k) {
      EigenArap a(frames[std::size_t(k)], edit.handles, targets_for(edit, frames[std::size_t(k)], diag));
      fac += a.factor_seconds;
      a.global_step();  // initial guess (R = I)
      const auto t = Clock::now();
      for (unsigned i = 0; i < N; ++i) {
        a.local_step();
        a.global_step();
      }
      it += seconds_since(t) / N;
    }
    eig_iter.push_back(it);
    eig_fac.push_back(fac);
  }

  // The libigl-style baseline solves the same problem as CGAL given the same
  // clamped weights: on the key frame, N + 1 global solves each (see
  // test_arap.cpp for the iteration counts).
  {
    const TriangleMesh& f = frames[std::size_t(key)];
    EigenArap a(f, edit.handles, key_targets);
    a.global_step();
    for (unsigned i = 0; i < N; ++i) {
      a.local_step();
      a.global_step();
    }
    std::vector<double> w(a.w);
    const auto c = meshseq_ref::cgal_arap(f, edit.handles, key_targets, N + 1, &a.edges, &w);
    double dev = 0;
    for (std::size_t i = 0; i < V; ++i)
      dev = std::max(dev, (a.x[i] - Eigen::Vector3d(c.positions[3 * i], c.positions[3 * i + 1],
                                                    c.positions[3 * i + 2])).norm());
    std::printf("check: libigl-style vs CGAL (same weights), key frame: max deviation %.2e of the "
                "diagonal\n", dev / diag);
  }

  const double ci = median(cgal_iter), ei = median(eig_iter);
  std::printf("\n| method | threads | setup (factorisation), s | one iteration, ms | ours / this |\n");
  std::printf("|---|---|---|---|---|\n");
  std::printf("| ours, space-time, %d frames (wall diff; stats: %.1f ms) | %zu | %.3f | %.1f | 1.00 |\n", K,
              1e3 * ours_stats, default_threads, ours_factor, 1e3 * ours_iter);
  std::printf("| ours, space-time, %d frames (wall diff; stats: %.1f ms) | 1 | %.3f | %.1f | %.2f |\n", K,
              1e3 * ours1_stats, ours1_factor, 1e3 * ours1_iter, ours_iter / ours1_iter);
  std::printf("| CGAL SMD ORIGINAL_ARAP, %d static runs (SparseLU) | 1 | %.3f | %.1f | %.2f |\n", K,
              median(cgal_pre), 1e3 * ci, ours_iter / ci);
  std::printf("| libigl-style Eigen SimplicialLLT, %d static runs | 1 | %.3f | %.1f | %.2f |\n", K,
              median(eig_fac), 1e3 * ei, ours_iter / ei);
  std::printf("\nours (%zu threads) per iteration / CGAL's %d static iterations: %.2f; at 1 thread: %.2f\n",
              default_threads, K, ours_iter / ci, ours1_iter / ci);
  std::printf("ours (%zu threads) per iteration / libigl-style %d static iterations: %.2f; at 1 thread: %.2f\n",
              default_threads, K, ours_iter / ei, ours1_iter / ei);
  return 0;
}
