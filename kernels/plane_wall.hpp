#pragma once
// Plane walls (the base, container sides): a plane through `point` with unit
// `normal` pointing to the side where grains live. Each wall has its own
// material (stiffness, restitution, friction). A wall is rigid and fixed: the
// reduced mass of a grain-wall contact is the grain's mass.
#include <kernels/contact_kinematics.hpp>
#include <kernels/contact_law.hpp>
#include <kernels/state.hpp>

#include <vector>

namespace talus {

struct PlaneWall {
  Vec3 point;
  Vec3 normal;  // unit
};

// Sphere against a plane: overlap r - (x - p).n, contact point in the middle
// of the overlap. Returns the force on the grain; adds its torque about the
// centre to `torque`. history is the (grain, wall) tangential displacement;
// v is the half-step velocity, v_predicted its extrapolation to the force's
// time (for the dashpot, see contact_law.hpp).
template <bool Friction, bool Damping, bool TrackEnergy>
KOKKOS_INLINE_FUNCTION Vec3 sphere_plane_force(const PlaneWall& wall, const PairLaw& law, const Vec3& x, const Real r,
                                               const Vec3& v, const Vec3& v_predicted, const Vec3& w_world,
                                               const Real m, const Real dt,
                                               Vec3& history, Vec3& torque, ContactDissipation& lost) {
  const Real overlap = r - dot(x - wall.point, wall.normal);
  if (overlap <= 0) {
    end_contact<Friction, TrackEnergy>(law, history, lost);
    return Vec3{0, 0, 0};
  }
  const Vec3 arm = -(r - Real(0.5) * overlap) * wall.normal;
  const Vec3 v_contact = point_velocity(v, w_world, arm);
  const Real vn_predicted = dot(v_predicted, wall.normal);  // the arm is along n: rotation adds no normal velocity
  const Vec3 f = contact_force<Friction, Damping, TrackEnergy>(law, m, wall.normal, overlap, v_contact, vn_predicted,
                                                               dt, history, lost);
  torque += cross(arm, f);
  return f;
}

// The scene's walls on the device.
inline DeviceView<PlaneWall*> upload_walls(const std::vector<PlaneWall>& walls) {
  DeviceView<PlaneWall*> out("walls", walls.size());
  auto host = Kokkos::create_mirror_view(out);
  for (std::size_t k = 0; k < walls.size(); ++k) host(k) = walls[k];
  Kokkos::deep_copy(out, host);
  return out;
}

KOKKOS_INLINE_FUNCTION Real sphere_plane_overlap(const PlaneWall& wall, const Vec3& x, const Real r) {
  return r - dot(x - wall.point, wall.normal);
}

}  // namespace talus
