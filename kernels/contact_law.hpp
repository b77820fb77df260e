#pragma once
// The contact law for one contact, shared by every shape family and by walls
// (docs/contact_model.md, "Contact law" and "Energy bookkeeping"): Hookean
// normal spring with a viscous dashpot, tangential spring on the accumulated
// tangential displacement xi (the history), Coulomb cap; no tangential
// damping.
//
// Convention: a contact has a first and a second side; n is the unit normal
// from the first side to the second; v_rel is the velocity of the second
// side's material point at the contact minus the first side's. The result is
// the force on the second side (the first gets its opposite).
//
// The dashpot takes the normal velocity at the time the force acts, which the
// caller predicts (contact_kinematics.hpp): the half-step velocity alone lags
// by dt/2 and biases e by O(dt). It is not clipped at zero force, so the
// contact is the linear spring-dashpot the scene's e stands for.
#include <kernels/materials.hpp>
#include <kernels/vec3.hpp>

namespace talus {

struct ContactDissipation {
  Real damping;
  Real friction;
};

// The sum of a grain pair's contact forces, as the pair's slot holds it: the
// first grain receives -force_on_second. Each pair writes only its own
// record, and grains gather them in pair order (step.hpp): no atomics.
struct PairForce {
  Vec3 force_on_second;
  Vec3 torque_on_first;
  Vec3 torque_on_second;
};

template <bool Friction, bool Damping, bool TrackEnergy>
KOKKOS_INLINE_FUNCTION Vec3 contact_force(const PairLaw& law, const Real m_red, const Vec3& n, const Real overlap,
                                          const Vec3& v_rel, const Real vn_predicted, const Real dt, Vec3& xi,
                                          ContactDissipation& lost) {
  Real fn = law.normal_stiffness * overlap;
  if constexpr (Damping) {
    const Real c = damping_coefficient(law, m_red);
    fn -= c * vn_predicted;
    if constexpr (TrackEnergy) lost.damping += c * vn_predicted * vn_predicted * dt;
  }
  (void)vn_predicted;
  Vec3 f = fn * n;
  if constexpr (Friction) {
    const Real kt = law.tangential_stiffness;
    if (kt > 0) {
      const Vec3 vt = v_rel - dot(v_rel, n) * n;
      const Vec3 xi_old = xi;
      const Vec3 loaded = xi + dt * vt;
      xi = loaded - dot(loaded, n) * n;
      const Real cap = law.friction * law.normal_stiffness * overlap / kt;
      const Real len2 = norm2(xi);
      if (len2 > cap * cap) xi = (cap / compat::sqrt(len2)) * xi;
      if constexpr (TrackEnergy)
        lost.friction += Real(0.5) * kt * (dot(xi_old + xi, vt) * dt - (norm2(xi) - norm2(xi_old)));
      f -= kt * xi;
    }
  }
  return f;
}

// A contact that ended: forget the history (its spring energy is lost).
template <bool Friction, bool TrackEnergy>
KOKKOS_INLINE_FUNCTION void end_contact(const PairLaw& law, Vec3& xi, ContactDissipation& lost) {
  if constexpr (Friction) {
    if constexpr (TrackEnergy) lost.friction += Real(0.5) * law.tangential_stiffness * norm2(xi);
    xi = Vec3{0, 0, 0};
  }
}

// Elastic energy stored in one contact.
template <bool Friction>
KOKKOS_INLINE_FUNCTION Real contact_elastic_energy(const PairLaw& law, const Real overlap, const Vec3& xi) {
  Real e = Real(0.5) * law.normal_stiffness * overlap * overlap;
  if constexpr (Friction) e += Real(0.5) * law.tangential_stiffness * norm2(xi);
  return e;
}

}  // namespace talus
