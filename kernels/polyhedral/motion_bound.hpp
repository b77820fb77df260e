#pragma once
// How far any core point of a grain has moved since the feature listing: the
// displacement bound u_i that decides a relisting, and the path P_i that the
// clearance skip compares against (docs/polyhedral_step.md, "When to list
// again" and "The skip"). Since the listing, a core vertex b of grain i has
// moved by at most u_i = |x_i - x_i0| + 2 |vec(q_i q_i0^*)| core_radius_i.
// Along periodic axes x is the unwrapped position (kernels/periodic_box.hpp):
// a wrap moves a grain by whole periods, which its pairs' image shifts take
// up, so it is no motion of the grain and calls for no relisting.
#include <kernels/compat.hpp>
#include <kernels/periodic_box.hpp>
#include <kernels/shape_table.hpp>
#include <kernels/state.hpp>

namespace talus {

// 2 |vec(q q0^*)| = 2 sin(theta / 2): the chord a unit arm sweeps rotating by
// the angle theta between the orientations q0 and q.
KOKKOS_INLINE_FUNCTION Real rotation_chord(const Quat& q, const Quat& q0) {
  const Quat d = q * conjugate(q0);
  return Real(2) * compat::sqrt(d.x * d.x + d.y * d.y + d.z * d.z);
}

namespace polyhedral {

// Grain poses the vertex motion is measured from: the listing's (for the
// displacement bound u_i) and the last step's (for the path P_i).
struct MotionReference {
  DeviceView<Vec3*> listing_position, last_position;
  DeviceView<Quat*> listing_orientation, last_orientation;
  DeviceView<Real*> path;  // P_i since the listing
};

// Adds this step's motion to every grain's path P_i and returns max_i u_i,
// the displacement bound since the listing (the header). image: the grains'
// periodic images (no rows: none).
inline Real track_vertex_motion(const GrainState& s, const ShapeTable& t, const MotionReference& ref,
                                const DeviceView<Vec3*>& image = {}, const PeriodicBox& box = {}) {
  auto position = s.position;
  auto orientation = s.orientation;
  auto shape = s.shape_id;
  auto core_radius = t.core_radius;
  const MotionReference r = ref;
  Real result = 0;
  Kokkos::parallel_reduce(
      "talus::polyhedral::motion::track", Kokkos::RangePolicy<ExecSpace>(0, s.count),
      KOKKOS_LAMBDA(const int i, Real& m) {
        const Vec3 x = unwrapped(position(i), image, box, i);
        const Quat q = orientation(i);
        const Real radius = core_radius(shape(i));
        r.path(i) += norm(x - r.last_position(i)) + rotation_chord(q, r.last_orientation(i)) * radius;
        r.last_position(i) = x;
        r.last_orientation(i) = q;
        const Real u = norm(x - r.listing_position(i)) + rotation_chord(q, r.listing_orientation(i)) * radius;
        if (u > m) m = u;
      },
      Kokkos::Max<Real>(result));
  return result;
}

// The current poses become the reference of a new listing (P = 0).
inline void reset_motion_reference(const GrainState& s, const MotionReference& ref,
                                   const DeviceView<Vec3*>& image = {}, const PeriodicBox& box = {}) {
  if (image.extent(0) == 0) {
    Kokkos::deep_copy(ref.listing_position, s.position);
    Kokkos::deep_copy(ref.last_position, s.position);
  } else {
    auto position = s.position;
    const MotionReference r = ref;
    Kokkos::parallel_for(
        "talus::polyhedral::motion::reset_unwrapped", Kokkos::RangePolicy<ExecSpace>(0, s.count),
        KOKKOS_LAMBDA(const int i) {
          const Vec3 x = unwrapped(position(i), image, box, i);
          r.listing_position(i) = x;
          r.last_position(i) = x;
        });
  }
  Kokkos::deep_copy(ref.listing_orientation, s.orientation);
  Kokkos::deep_copy(ref.last_orientation, s.orientation);
  Kokkos::deep_copy(ref.path, Real(0));
}

}  // namespace polyhedral
}  // namespace talus
