#pragma once
// Euler's rotation equations of a rigid body in its principal (body) frame,
// written once: the integrator's half kicks (integrate.hpp) and the dashpot's
// prediction of a contact point's velocity (contact_kinematics.hpp) use them.
#include <kernels/vec3.hpp>

namespace talus {

// dw/dt = I^-1 (T_b - w x (I w)), I the principal moments (diagonal).
KOKKOS_INLINE_FUNCTION Vec3 body_angular_acceleration(const Vec3& inertia, const Vec3& w_body, const Vec3& torque_body) {
  const Vec3 iw{inertia.x * w_body.x, inertia.y * w_body.y, inertia.z * w_body.z};
  const Vec3 rhs = torque_body - cross(w_body, iw);
  return Vec3{rhs.x / inertia.x, rhs.y / inertia.y, rhs.z / inertia.z};
}

}  // namespace talus
