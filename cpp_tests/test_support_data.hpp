// Data shared by the operator and ARAP tests: frames of the shared sequences
// (read with the plain reader, so positions are the file's exact values) and
// a synthetic bending tube that is smooth in time.
#pragma once

#include "reference/reference.hpp"
#include "test_support.hpp"

#include <meshseq.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace meshseq_test {

using meshseq_ref::TriangleMesh;

// Frame k of a shared sequence ("elastic-cow", "samba", "horse-gallop").
inline TriangleMesh read_frame(const std::string& data, const std::string& name, int k) {
  return meshseq_ref::read_obj_plain(frame_path(data + "/" + name, k));
}

// A tube of radius ~0.3 and length 2 (open ends: two boundary loops), whose
// centre line bends into a circular arc of curvature kappa(t), with a radius
// that breathes and a twist: every position is an analytic (C-infinity)
// function of t. 24 vertices around, 30 rings: V = 720, F = 1392.
inline TriangleMesh bending_tube(double t) {
  constexpr int n_around = 24, n_rings = 30;
  constexpr double kPi = 3.14159265358979323846;
  const double length = 2.0;
  const double kappa = 0.6 + 0.3 * std::sin(0.7 * t);
  const double twist = 0.25 * std::sin(0.5 * t);
  TriangleMesh m;
  for (int r = 0; r < n_rings; ++r) {
    const double s = length * r / (n_rings - 1);
    const double a = kappa * s;
    // Arc of curvature kappa in the x-y plane, tangent x at s = 0.
    const double cx = std::sin(a) / kappa, cy = (1.0 - std::cos(a)) / kappa;
    const double nx = -std::sin(a), ny = std::cos(a);  // in-plane normal
    const double radius = 0.3 * (1.0 + 0.1 * std::sin(t + 1.5 * s));
    for (int j = 0; j < n_around; ++j) {
      const double phi = 2.0 * kPi * j / n_around + twist * s;
      const double u = radius * std::cos(phi), w = radius * std::sin(phi);
      m.positions.insert(m.positions.end(), {cx + u * nx, cy + u * ny, w});
    }
  }
  for (int r = 0; r + 1 < n_rings; ++r) {
    for (int j = 0; j < n_around; ++j) {
      const auto v = [&](int rr, int jj) {
        return static_cast<std::uint32_t>(rr * n_around + (jj % n_around));
      };
      m.triangles.insert(m.triangles.end(), {v(r, j), v(r + 1, j), v(r + 1, j + 1)});
      m.triangles.insert(m.triangles.end(), {v(r, j), v(r + 1, j + 1), v(r, j + 1)});
    }
  }
  return m;
}

// A sequence from frames that share `frames[0]`'s triangles.
inline meshseq::Sequence make_sequence(const std::vector<const TriangleMesh*>& frames,
                                       const std::vector<double>& times = {}) {
  std::vector<double> positions;
  for (const TriangleMesh* f : frames) {
    positions.insert(positions.end(), f->positions.begin(), f->positions.end());
  }
  return meshseq::Sequence::from_f64(frames[0]->n_vertices(), frames[0]->triangles,
                                     frames.size(), positions, times);
}

inline double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (const double x : v) m = std::max(m, std::abs(x));
  return m;
}

}  // namespace meshseq_test

// As MESHSEQ_REQUIRE_DATA, and the named sequence's folder must exist too.
#define MESHSEQ_REQUIRE_SEQUENCE(var, name)                                       \
  MESHSEQ_REQUIRE_DATA(var);                                                      \
  do {                                                                            \
    struct stat st_ {};                                                           \
    const std::string dir_ = var + "/" + (name);                                  \
    if (stat(dir_.c_str(), &st_) != 0 || !S_ISDIR(st_.st_mode)) {                 \
      if (meshseq_test::under_ci()) {                                             \
        FAIL() << "CI=true but " << dir_ << " is missing";                        \
      }                                                                           \
      GTEST_SKIP() << "skipping: " << dir_ << " is missing";                      \
    }                                                                             \
  } while (0)
