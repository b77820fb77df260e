#pragma once
// The contact law of DESIGN.md for one contact, shared by every shape family
// and by walls: Hookean normal spring with viscous damping, tangential spring
// on the accumulated tangential displacement xi (history), Coulomb cap.
//
// Convention: a contact has a first and a second side; n is the unit normal
// pointing from the first side to the second; v_rel is the velocity of the
// second side's material point at the contact minus the first side's. The
// result is the force on the second side (the first gets its opposite).
//
// Normal: F_n = (Kn delta - c v_n) n, c from the damping ratio and the reduced
// mass. v_n is the normal relative velocity at the time the force acts
// (t + dt): the caller predicts it from the half-step velocities and the last
// accelerations (v + a dt/2), which keeps the dashpot second order; the
// half-step velocity alone lags by a dt/2 and biases e by O(dt). The dashpot is not clipped at zero force: that
// is the linear spring-dashpot whose restitution is
// e = exp(-pi zeta / sqrt(1 - zeta^2)) and whose contact lasts
// pi / sqrt(Kn/m - (c/2m)^2), the values the scene's e stands for.
// Tangential (MechSys reference): xi += v_t dt with the half-step (midpoint)
// velocity, then its normal component is
// removed, then |xi| <= mu Kn delta / Kt (rescaled on slip); F_t = -Kt xi. No
// tangential damping.
//
// Energy bookkeeping (TrackEnergy): damping dissipates c v_n^2 dt per step;
// friction dissipates the work of the spring force, taken at the middle of the
// step, minus what the spring stored:
//   Kt (xi_old + xi_new)/2 . v_t dt - Kt (|xi_new|^2 - |xi_old|^2) / 2,
// exactly 0 while the contact sticks and mu Kn delta |v_t| dt while it slides
// (the slip work, even when one step's slip exceeds the spring's elastic
// range), plus what the re-projection removes; and the energy left in the
// spring when a contact ends.
#include <kernels/materials.hpp>
#include <kernels/vec3.hpp>

namespace talus {

struct ContactDissipation {
  Real damping;
  Real friction;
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
