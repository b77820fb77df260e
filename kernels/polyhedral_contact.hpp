#pragma once
// Contact geometry of one sphero-polyhedral feature pair, and the force and
// torque it puts on both grains.
//
// From the closest points p_i, p_j of the two core features, the unit normal n
// from grain i to grain j and the (signed) core distance d:
//   overlap  delta = r_i + r_j - d            (contact when delta > 0)
//   point    x = p_i + a n, a = (r_i^2 - r_j^2 + d^2) / (2 d)
// the MechSys rule: the plane of the circle where the two dilation spheres of
// radii r_i at p_i and r_j at p_j meet (the midpoint of the overlap for equal
// radii). a is clamped to the overlap interval [d - r_j, r_i] along n, which it
// leaves only where the spheres do not meet in a circle (d < |r_i - r_j|, a
// deep contact, or d <= 0 after the cores passed each other); the clamp is
// continuous in d, and for equal radii a = d / 2 for every d.
// For d = p_j - p_i along n this is the formula of DESIGN.md; where the feature
// rules orient n (see feature_pairs.hpp) d may be negative and n still points
// from i to j, so deep contacts push the grains apart instead of together.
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

struct ContactWrench {
  Vec3 force_i, torque_i;  // on grain i, torque about its centre of mass
  Vec3 force_j, torque_j;  // on grain j
};

// The force on grain j is normal_force * n + tangential_force (the force on i
// is its opposite), acting at point; positive normal_force pushes j away from i.
KOKKOS_INLINE_FUNCTION ContactWrench contact_wrench(Real normal_force, const Vec3& tangential_force, const Vec3& normal,
                                                    const Vec3& point, const Vec3& centre_i, const Vec3& centre_j) {
  ContactWrench w;
  w.force_j = normal_force * normal + tangential_force;
  w.force_i = -w.force_j;
  w.torque_i = cross(point - centre_i, w.force_i);
  w.torque_j = cross(point - centre_j, w.force_j);
  return w;
}

}  // namespace talus
