#pragma once
// Test helper: exact distance from a point to a convex core (0 inside), by
// brute force over its features. Independent of the library's moment code,
// so Monte-Carlo integrals built on it check that code.
#include "core/shape.hpp"

#include <algorithm>
#include <cmath>

namespace talus::core::testing {

inline double distance_to_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

inline double distance_to_core(const Shape& s, const Eigen::Vector3d& p) {
  if (s.is_sphere()) return (p - s.vertices[0]).norm();
  bool inside = true;
  for (const Face& f : s.faces) inside = inside && f.normal.dot(p) <= f.offset;
  if (inside) return 0.0;
  double best = INFINITY;
  for (const auto& v : s.vertices) best = std::min(best, (p - v).norm());
  for (const auto& e : s.edges) best = std::min(best, distance_to_segment(p, s.vertices[e[0]], s.vertices[e[1]]));
  for (const Face& f : s.faces) {
    const double h = f.normal.dot(p) - f.offset;
    const Eigen::Vector3d q = p - h * f.normal;
    bool within = true;
    const std::size_t n = f.loop.size();
    for (std::size_t i = 0; i < n && within; ++i) {
      const Eigen::Vector3d& a = s.vertices[f.loop[i]];
      const Eigen::Vector3d& b = s.vertices[f.loop[(i + 1) % n]];
      within = (b - a).cross(q - a).dot(f.normal) >= 0.0;
    }
    if (within) best = std::min(best, std::abs(h));
  }
  return best;
}

}  // namespace talus::core::testing
