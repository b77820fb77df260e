// Oblique impact of a sphere on a plane wall at constant normal speed and
// increasing tangential speed (Chung & Ooi 2011, test 4: alumina sphere,
// R = 2.55 mm, rho = 4000 kg/m^3, v_n = 3.9 m/s, e = 0.98, mu = 0.092), against
// the rigid-body limits of a solid sphere:
//  - gross sliding, v_t > 7/2 mu (1 + e) v_n: friction impulse mu J_n, so
//    v_t' = v_t - mu (1 + e) v_n and omega' R = 5/2 mu (1 + e) v_n;
//  - at every angle: |J_t| <= mu J_n (Coulomb), and the angular momentum about
//    the contact point is conserved: v_t - v_t' = 2/5 omega' R.
// Below the sliding threshold the tangential spring governs the rebound, as in
// Chung & Ooi's linear-spring results. With Kt = 2/7 Kn the contact point's
// tangential oscillation (effective mass 2/7 m) has the normal frequency, so a
// contact that never slips (v_t < 7/2 mu v_n, since Kt xi / Kn delta = 2/7
// v_t / v_n) reverses the contact point's tangential velocity in one contact:
// v_t' = 3/7 v_t and omega' R = 10/7 v_t (nearly undamped, e = 0.98).
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/physics/impact_helpers.hpp"

namespace talus::test {
namespace {

constexpr double kR = 2.55e-3, kRho = 4000, kVn = 3.9, kE = 0.98, kMu = 0.092;

struct Rebound {
  double vt_out, spin_out, vn_out;
};

Rebound oblique_impact(double vt) {
  SceneDescription scene = open_scene();
  // Stiff (max overlap 0.4 % of R) so the lever arm R - delta/2 is close to the rigid R.
  const Material m = make_material(1e8, 2.0 / 7.0 * 1e8, kE, kMu);
  scene.materials = {m};
  WallDescription base;
  base.material = m;
  scene.walls = {base};
  add_sphere(scene, {0, 0, kR * 1.001}, kR, kRho, 0, {vt, 0, -kVn});
  Simulation sim(scene);
  EXPECT_TRUE(sim.physics().friction && sim.physics().damping && sim.physics().walls);
  auto overlap = [](const Simulation& s) { return kR - s.grains()[0].position[2]; };
  auto separation = [](const Simulation& s) { return s.grains()[0].velocity[2]; };
  const ImpactRecord r = record_impact(sim, overlap, separation, 1e-3);
  EXPECT_TRUE(r.complete());
  const auto g = sim.grains()[0];
  return {g.velocity[0], g.angular_velocity[1] * kR, g.velocity[2]};
}

TEST(ObliqueImpact, RigidBodyLimits) {
  const double threshold = 3.5 * kMu * (1 + kE) * kVn;  // v_t of the sliding/rolling transition
  std::printf("Chung & Ooi test 4: sliding threshold v_t = %.4f m/s\n", threshold);
  for (double ratio : {0.1, 0.3, 0.6, 0.9, 1.2, 1.5, 2.0, 4.0, 8.0}) {
    const double vt = ratio * threshold;
    const Rebound out = oblique_impact(vt);
    const double jn = 1 + out.vn_out / kVn;   // normal impulse / (m v_n) = 1 + e
    const double jt = (vt - out.vt_out) / kVn;  // friction impulse / (m v_n)
    std::printf("v_t/threshold=%.2f  e_n=%.4f  v_t'/v_t=%.4f  omega'R/v_t=%.4f  J_t/(mu J_n)=%.4f\n", ratio,
                out.vn_out / kVn, out.vt_out / vt, out.spin_out / vt, jt / (kMu * jn));
    EXPECT_NEAR(out.vn_out / kVn, kE, 0.01 * kE);
    EXPECT_LE(jt, kMu * jn * 1.01);
    EXPECT_NEAR(vt - out.vt_out, 0.4 * out.spin_out, 0.01 * (vt - out.vt_out) + 1e-9);
    if (vt < 3.5 * kMu * kVn) {
      EXPECT_NEAR(out.vt_out / vt, 3.0 / 7.0, 0.01 * 3.0 / 7.0);
      EXPECT_NEAR(out.spin_out / vt, 10.0 / 7.0, 0.01 * 10.0 / 7.0);
    }
    if (ratio > 1) {
      const double vt_theory = vt - kMu * (1 + kE) * kVn;
      const double spin_theory = 2.5 * kMu * (1 + kE) * kVn;
      EXPECT_NEAR(out.vt_out, vt_theory, 0.01 * vt_theory);
      EXPECT_NEAR(out.spin_out, spin_theory, 0.01 * spin_theory);
    }
  }
}

}  // namespace
}  // namespace talus::test
