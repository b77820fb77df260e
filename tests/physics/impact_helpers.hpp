#pragma once
// Shared set-ups of the physics tests: two-body impacts recorded every step.
#include "core/simulation.hpp"

#include <cmath>
#include <vector>

namespace talus::test {

constexpr double kDensity = 2650;  // kg/m^3
constexpr double kRadius = 1e-3;   // m (d = 2 mm, the paper's cell size)
constexpr double kStiffness = 1e5; // N/m (about the paper-equivalent Kn)

inline Material make_material(double kn, double kt, double e, double mu) {
  Material m;
  m.normal_stiffness = kn;
  m.tangential_stiffness = kt;
  m.damping_ratio = damping_ratio_from_restitution(e);
  m.friction = mu;
  return m;
}

inline SceneDescription open_scene(const Array3& gravity = {0, 0, 0}) {
  SceneDescription s;
  s.gravity = gravity;
  s.domain_lo = {-0.02, -0.02, -0.02};
  s.domain_hi = {0.02, 0.02, 0.02};
  return s;
}

// Linear spring-dashpot contact with k, reduced mass m and damping ratio zeta:
// duration pi / omega_d, omega_d = sqrt(k/m - (c/2m)^2), c = 2 zeta sqrt(k m).
inline double analytic_contact_duration(double k, double m_red, double zeta) {
  const double c = 2 * zeta * std::sqrt(k * m_red);
  return kPi / std::sqrt(k / m_red - (c / (2 * m_red)) * (c / (2 * m_red)));
}

// An impact seen through one overlap signal: start and end times of the
// contact interpolated linearly between steps, and the approach/separation
// speeds along the normal before and after.
struct ImpactRecord {
  double contact_start = -1;
  double contact_end = -1;
  double normal_speed_in = 0;
  double normal_speed_out = 0;
  bool complete() const { return contact_start >= 0 && contact_end > contact_start; }
  double duration() const { return contact_end - contact_start; }
  double restitution() const { return normal_speed_out / normal_speed_in; }
};

// overlap(sim) and normal_velocity(sim) (separation rate, > 0 when parting)
// are sampled every step until the contact has ended plus a few steps.
template <class Overlap, class NormalVelocity>
ImpactRecord record_impact(Simulation& sim, Overlap overlap, NormalVelocity normal_velocity, double max_time) {
  ImpactRecord r;
  double t_prev = sim.time();
  double d_prev = overlap(sim);
  r.normal_speed_in = -normal_velocity(sim);
  const long max_steps = std::lround(max_time / sim.time_step());
  for (long n = 0; n < max_steps; ++n) {
    sim.run_steps(1);
    const double t = sim.time(), d = overlap(sim);
    if (r.contact_start < 0 && d_prev <= 0 && d > 0) r.contact_start = t_prev + (t - t_prev) * (-d_prev) / (d - d_prev);
    if (r.contact_start >= 0 && d_prev > 0 && d <= 0) {
      r.contact_end = t_prev + (t - t_prev) * d_prev / (d_prev - d);
      sim.run_steps(2);  // speeds are constant once apart (no gravity in these set-ups)
      r.normal_speed_out = normal_velocity(sim);
      return r;
    }
    t_prev = t;
    d_prev = d;
  }
  return r;
}

}  // namespace talus::test
