#pragma once
// Velocities at a contact point, shared by every shape family and by walls:
// the relative velocity the contact law takes (contact_law.hpp), and the
// normal velocity predicted at the force's time for the dashpot
// (docs/contact_model.md, "Dashpot"): the half-step velocity extrapolated by
// dt/2 with the last step's accelerations.
#include <kernels/rigid_body.hpp>
#include <kernels/vec3.hpp>

namespace talus {

// Velocity of the material point at `arm` from the centre of a body moving
// at v and spinning at w (both world frame).
KOKKOS_INLINE_FUNCTION Vec3 point_velocity(const Vec3& v, const Vec3& w, const Vec3& arm) { return v + cross(w, arm); }

// Velocity of the second side's material point minus the first's.
KOKKOS_INLINE_FUNCTION Vec3 relative_contact_velocity(const Vec3& v_first, const Vec3& w_first, const Vec3& arm_first,
                                                      const Vec3& v_second, const Vec3& w_second,
                                                      const Vec3& arm_second) {
  return point_velocity(v_second, w_second, arm_second) - point_velocity(v_first, w_first, arm_first);
}

// Velocity of the material point at `arm` of a rigid body, extrapolated by
// dt_ahead with the last step's accelerations (contact force and torque,
// gravity; Euler's equations for the spin). dt_ahead = 0 gives the present
// velocity.
KOKKOS_INLINE_FUNCTION Vec3 predicted_point_velocity(const Vec3& v, const Vec3& w_body, const Quat& q,
                                                     const Vec3& inertia, const Real m, const Vec3& force,
                                                     const Vec3& torque_world, const Vec3& gravity, const Vec3& arm,
                                                     const Real dt_ahead) {
  const Vec3 tb = rotate_inverse(q, torque_world);
  const Vec3 w_ahead = w_body + dt_ahead * body_angular_acceleration(inertia, w_body, tb);
  return point_velocity(v + dt_ahead * (force / m + gravity), rotate(q, w_ahead), arm);
}

// Spheres: the arm is along n, so the spin adds nothing to the normal
// velocity and only the centres' velocities are extrapolated.
KOKKOS_INLINE_FUNCTION Vec3 predicted_centre_velocity(const Vec3& v, const Vec3& force, const Real m,
                                                      const Vec3& gravity, const Real dt_ahead) {
  return v + dt_ahead * (force / m + gravity);
}

// The same for a pair of spheres, second minus first (gravity cancels).
KOKKOS_INLINE_FUNCTION Vec3 predicted_relative_centre_velocity(const Vec3& v_first, const Vec3& f_first,
                                                               const Real m_first, const Vec3& v_second,
                                                               const Vec3& f_second, const Real m_second,
                                                               const Real dt_ahead) {
  return v_second - v_first + dt_ahead * (f_second / m_second - f_first / m_first);
}

}  // namespace talus
