#pragma once
// Rigid walls (docs/contact_model.md, "Walls"): a plane, or a cylinder that
// grains touch from inside or from outside, each with its own material and,
// optionally, a prescribed motion (kernels/wall_motion.hpp). A wall is
// infinitely massive: the reduced mass of a grain-wall contact is the
// grain's mass, and the contact law sees the grain's velocity relative to the
// wall's material at the contact point.
#include <kernels/contact_kinematics.hpp>
#include <kernels/contact_law.hpp>
#include <kernels/state.hpp>

#include <vector>

namespace talus {

// A mesh wall's row here carries its material, load and pose rows; its
// triangles are kernels/mesh_wall.hpp's, and wall_gap sees no surface.
enum class WallShape : int { Plane = 0, Cylinder = 1, Mesh = 2 };

struct RigidWall {
  WallShape shape = WallShape::Plane;
  Vec3 point{0, 0, 0};   // plane: a point of it; cylinder: a point of the axis (a finite one's first end)
  Vec3 normal{0, 0, 1};  // plane: unit normal to the grains' side; cylinder: unit axis
  Real radius = 0;       // cylinder
  Real length = 0;       // cylinder: along the axis from `point`; 0 is infinite
  bool inside = true;    // cylinder: grains inside it
  // The wall material's velocity at x is velocity + angular_velocity x (x - pivot).
  bool moving = false;
  Vec3 velocity{0, 0, 0};
  Vec3 angular_velocity{0, 0, 0};
  Vec3 pivot{0, 0, 0};
  // Its rotation since t = 0 about `point`'s path: a mesh wall's triangles
  // stand at point + rotate(turn, X - point(0)) (kernels/mesh_wall.hpp).
  Quat turn{1, 0, 0, 0};
};

// Where a point stands from a wall's surface: its signed distance (positive
// on the grains' side) and the unit normal there, pointing to the grains.
struct WallGap {
  Real distance;
  Vec3 normal;
};

// A point beyond a finite cylinder's ends, or on a cylinder's axis (where the
// normal is undefined; no grain of a valid scene is there), touches nothing.
inline constexpr Real kNoWallContact = Real(1e300);

// `bounded` false ignores a finite cylinder's ends. The distance is
// 1-Lipschitz in the point, so a point within `reach` of a centre is at
// least gap(centre) - reach from the surface (the skip of wall_contacts).
KOKKOS_INLINE_FUNCTION WallGap wall_gap(const RigidWall& w, const Vec3& p, const bool bounded = true) {
  if (w.shape == WallShape::Plane) return {dot(p - w.point, w.normal), w.normal};
  if (w.shape == WallShape::Mesh) return {kNoWallContact, w.normal};
  const Vec3 d = p - w.point;
  const Real s = dot(d, w.normal);
  const Vec3 radial = d - s * w.normal;
  const Real rho = norm(radial);
  if (rho == 0 || (bounded && w.length > 0 && (s < 0 || s > w.length))) return {kNoWallContact, w.normal};
  const Vec3 u = radial / rho;
  return w.inside ? WallGap{w.radius - rho, -u} : WallGap{rho - w.radius, u};
}

KOKKOS_INLINE_FUNCTION Vec3 wall_velocity(const RigidWall& w, const Vec3& x) {
  return w.velocity + cross(w.angular_velocity, x - w.pivot);
}

// Sphere against a wall: overlap r - gap, contact point in the middle of the
// overlap. Returns the force on the grain; adds its torque about the centre
// to `torque`. history is the (grain, wall) tangential displacement; v is the
// half-step velocity, v_predicted its extrapolation to the force's time (for
// the dashpot, see contact_law.hpp).
template <bool Friction, bool Damping, bool TrackEnergy>
KOKKOS_INLINE_FUNCTION Vec3 sphere_wall_force(const RigidWall& wall, const PairLaw& law, const Vec3& x, const Real r,
                                              const Vec3& v, const Vec3& v_predicted, const Vec3& w_world,
                                              const Real m, const Real dt, Vec3& history, Vec3& torque,
                                              ContactDissipation& lost) {
  const WallGap gap = wall_gap(wall, x);
  const Real overlap = r - gap.distance;
  if (overlap <= 0) {
    end_contact<Friction, TrackEnergy>(law, history, lost);
    return Vec3{0, 0, 0};
  }
  const Vec3 arm = -(r - Real(0.5) * overlap) * gap.normal;
  Vec3 v_contact = point_velocity(v, w_world, arm);
  Real vn_predicted = dot(v_predicted, gap.normal);  // the arm is along n: rotation adds no normal velocity
  if (wall.moving) {
    const Vec3 v_wall = wall_velocity(wall, x + arm);
    v_contact -= v_wall;
    vn_predicted -= dot(v_wall, gap.normal);
  }
  const Vec3 f = contact_force<Friction, Damping, TrackEnergy>(law, m, gap.normal, overlap, v_contact, vn_predicted,
                                                               dt, history, lost);
  torque += cross(arm, f);
  return f;
}

KOKKOS_INLINE_FUNCTION Real sphere_wall_overlap(const RigidWall& wall, const Vec3& x, const Real r) {
  return r - wall_gap(wall, x).distance;
}

// The scene's walls on the device.
inline DeviceView<RigidWall*> upload_walls(const std::vector<RigidWall>& walls) {
  DeviceView<RigidWall*> out("walls", walls.size());
  auto host = Kokkos::create_mirror_view(out);
  for (std::size_t k = 0; k < walls.size(); ++k) host(k) = walls[k];
  Kokkos::deep_copy(out, host);
  return out;
}

// New poses and velocities of the same walls (moving walls, once a step).
inline void copy_walls(const std::vector<RigidWall>& walls, const DeviceView<RigidWall*>& device) {
  Kokkos::View<const RigidWall*, Kokkos::HostSpace, Kokkos::MemoryTraits<Kokkos::Unmanaged>> host(walls.data(),
                                                                                                walls.size());
  Kokkos::deep_copy(device, host);
}

}  // namespace talus
