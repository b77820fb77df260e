#pragma once
// Velocity Verlet in kick-drift-kick form. Translation: v += (F/m + g) dt/2,
// x += v dt, forces at the new positions, v += (F/m + g) dt/2: second order.
// Rotation in the body frame: Euler's equations (rigid_body.hpp) for the half
// kicks, and the orientation advanced by the exact rotation of the
// half-step angular velocity, q <- q * exp(w dt / 2), renormalised. For a
// sphere (isotropic I) the gyroscopic term vanishes and the rotation is exact;
// for anisotropic bodies the explicit gyroscopic term makes the kicks first
// order in that term only (docs/time_step.md).
#include <kernels/pair_list.hpp>
#include <kernels/periodic_box.hpp>
#include <kernels/rigid_body.hpp>
#include <kernels/state.hpp>

namespace talus {

KOKKOS_INLINE_FUNCTION void half_kick(const Real h, const Real m, const Vec3& inertia, const Quat& q, const Vec3& force,
                                      const Vec3& torque_world, const Vec3& gravity, Vec3& v, Vec3& w_body) {
  v += h * (force / m + gravity);
  w_body += h * body_angular_acceleration(inertia, w_body, rotate_inverse(q, torque_world));
}

// q * exp(w dt / 2): rotation by |w| dt about w (body frame), exact for constant w.
KOKKOS_INLINE_FUNCTION Quat advance_orientation(const Quat& q, const Vec3& w_body, const Real dt) {
  const Real angle = norm(w_body) * dt;
  if (angle < Real(1e-300)) return q;
  const Real half = Real(0.5) * angle;
  const Real s = compat::sin(half) / norm(w_body);
  const Quat dq{compat::cos(half), s * w_body.x, s * w_body.y, s * w_body.z};
  return normalized(q * dq);
}

// First half kick and drift for every grain. Returns the largest squared
// displacement from the pair list's reference positions (for the rebuild test).
// Along periodic axes a grain leaving the box is wrapped back (its image
// counts the periods) and its reference moves with it, so a wrap alone does
// not call for a rebuild.
inline Real kick_drift(const GrainState& s, const DeviceView<Vec3*>& reference, const Vec3 gravity, const Real dt,
                       const PeriodicBox& box = PeriodicBox{}, const DeviceView<Vec3*>& image = {}) {
  auto position = s.position;
  auto orientation = s.orientation;
  auto velocity = s.velocity;
  auto angular_velocity = s.angular_velocity;
  auto force = s.force;
  auto torque = s.torque;
  auto mass = s.mass;
  auto inertia = s.principal_inertia;
  const Real h = Real(0.5) * dt;
  Real max_d2 = 0;
  Kokkos::parallel_reduce(
      "talus::integrate::kick_drift", Kokkos::RangePolicy<ExecSpace>(0, s.count),
      KOKKOS_LAMBDA(const int i, Real& m) {
        Vec3 v = velocity(i);
        Vec3 w = angular_velocity(i);
        const Quat q = orientation(i);
        half_kick(h, mass(i), inertia(i), q, force(i), torque(i), gravity, v, w);
        Vec3 x = position(i) + dt * v;
        Vec3 ref = reference(i);
        if (box.any()) {
          Vec3 n = image(i);
          const Vec3 removed = wrap_grain(box, x, n);
          if (removed.x != 0 || removed.y != 0 || removed.z != 0) {
            image(i) = n;
            ref = ref - periods_length(box, removed);
            reference(i) = ref;
          }
        }
        velocity(i) = v;
        angular_velocity(i) = w;
        position(i) = x;
        orientation(i) = advance_orientation(q, w, dt);
        const Real d2 = norm2(x - ref);
        if (d2 > m) m = d2;
      },
      Kokkos::Max<Real>(max_d2));
  return max_d2;
}

}  // namespace talus
