#pragma once
// Contact geometry of one sphero-polyhedral feature pair from the closest
// points of its core features (docs/narrow_phase.md, "Contact point"):
// overlap r_i + r_j - d, and the MechSys contact point at
// a = (r_i^2 - r_j^2 + d^2) / (2 d) from p_i along n, clamped to the overlap
// interval [d - r_j, r_i] (continuous in d). d is signed: n points from i to
// j even for a deep contact, which therefore pushes the grains apart.
#include <kernels/config.hpp>
#include <kernels/feature_distance.hpp>
#include <kernels/vec3.hpp>

namespace talus {

struct PolyhedralContactGeometry {
  Vec3 normal;   // unit, from grain i to grain j
  Vec3 point;    // contact point, world frame
  Real overlap;  // r_i + r_j - distance
};

KOKKOS_INLINE_FUNCTION Real contact_point_offset(Real r_i, Real r_j, Real d) {
  const Real lo = d - r_j, hi = r_i;  // the overlap interval along n from p_i
  const Real dr = r_i - r_j;
  const Real adr = dr < Real(0) ? -dr : dr;
  if (d > adr && d > Real(0)) {
    const Real a = (r_i * r_i - r_j * r_j + d * d) / (Real(2) * d);
    return a < lo ? lo : (a > hi ? hi : a);
  }
  if (dr > Real(0)) return hi;
  if (dr < Real(0)) return lo;
  return Real(0.5) * d;
}

KOKKOS_INLINE_FUNCTION PolyhedralContactGeometry polyhedral_contact_geometry(const FeatureDistance& f, Real r_i,
                                                                             Real r_j) {
  PolyhedralContactGeometry c;
  c.normal = f.normal;
  c.overlap = r_i + r_j - f.distance;
  c.point = f.p_i + contact_point_offset(r_i, r_j, f.distance) * f.normal;
  return c;
}

}  // namespace talus
