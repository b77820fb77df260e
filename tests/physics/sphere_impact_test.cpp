// Head-on impacts against the linear spring-dashpot's closed forms: the
// restitution the scene asks for and the contact duration
// pi / sqrt(k/m_red - (c/2 m_red)^2); elastic rebound and its convergence in dt.
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/physics/impact_helpers.hpp"

namespace talus::test {
namespace {

double norm3(const Array3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// Two equal spheres approaching along x at relative speed v.
struct SphereSphere {
  SceneDescription scene;
  explicit SphereSphere(double e, double v, double gap = 0.2 * kRadius) {
    scene = open_scene();
    scene.materials = {make_material(kStiffness, 0, e, 0)};
    const double x = kRadius + 0.5 * gap;
    add_sphere(scene, {-x, 0, 0}, kRadius, kDensity, 0, {0.5 * v, 0, 0});
    add_sphere(scene, {x, 0, 0}, kRadius, kDensity, 0, {-0.5 * v, 0, 0});
  }
  static double overlap(const Simulation& sim) {
    const auto g = sim.grains();
    return 2 * kRadius - (g[1].position[0] - g[0].position[0]);
  }
  static double separation_rate(const Simulation& sim) {
    const auto g = sim.grains();
    return g[1].velocity[0] - g[0].velocity[0];
  }
  double mass() const { return scene.grains[0].mass; }
};

// A sphere falling on a plane wall z = 0 (no gravity: the impact alone).
struct SphereWall {
  SceneDescription scene;
  explicit SphereWall(double e, double v, double gap = 0.1 * kRadius) {
    scene = open_scene();
    scene.materials = {make_material(kStiffness, 0, e, 0)};
    WallDescription base;
    base.material = make_material(kStiffness, 0, e, 0);
    scene.walls = {base};
    add_sphere(scene, {0, 0, kRadius + gap}, kRadius, kDensity, 0, {0, 0, -v});
  }
  static double overlap(const Simulation& sim) { return kRadius - sim.grains()[0].position[2]; }
  static double separation_rate(const Simulation& sim) { return sim.grains()[0].velocity[2]; }
  double mass() const { return scene.grains[0].mass; }
};

class RestitutionTest : public ::testing::TestWithParam<double> {};

TEST_P(RestitutionTest, SphereSphereHeadOn) {
  const double e = GetParam();
  SphereSphere setup(e, 0.5);
  Simulation sim(setup.scene);
  const ImpactRecord r = record_impact(sim, SphereSphere::overlap, SphereSphere::separation_rate, 0.01);
  ASSERT_TRUE(r.complete());
  // Pair: stiffness in series (Kn/2), reduced mass m/2.
  const double t_c = analytic_contact_duration(0.5 * kStiffness, 0.5 * setup.mass(), damping_ratio_from_restitution(e));
  std::printf("sphere-sphere e=%.2f: measured e=%.5f  t_c=%.5e s (analytic %.5e s, %.0f steps)\n", e, r.restitution(),
              r.duration(), t_c, t_c / sim.time_step());
  EXPECT_NEAR(r.restitution(), e, 0.01 * e);
  EXPECT_NEAR(r.duration(), t_c, 0.02 * t_c);
}

TEST_P(RestitutionTest, SphereWallHeadOn) {
  const double e = GetParam();
  SphereWall setup(e, 0.5);
  Simulation sim(setup.scene);
  const ImpactRecord r = record_impact(sim, SphereWall::overlap, SphereWall::separation_rate, 0.01);
  ASSERT_TRUE(r.complete());
  // Wall and grain stiffness in series (equal: Kn/2), reduced mass m.
  const double t_c = analytic_contact_duration(0.5 * kStiffness, setup.mass(), damping_ratio_from_restitution(e));
  std::printf("sphere-wall e=%.2f: measured e=%.5f  t_c=%.5e s (analytic %.5e s)\n", e, r.restitution(), r.duration(),
              t_c);
  EXPECT_NEAR(r.restitution(), e, 0.01 * e);
  EXPECT_NEAR(r.duration(), t_c, 0.02 * t_c);
}

INSTANTIATE_TEST_SUITE_P(Restitutions, RestitutionTest, ::testing::Values(0.1, 0.3, 0.5, 0.8, 0.95));

// e = 1, mu = 0: the rebound speed equals the impact speed. The error comes
// from the integrator only; measured at the default dt and at dt/2, dt/4, dt/8.
// The contact starts exactly at t = 0 (spheres touching) so the onset does not
// fall at a different phase of the step for each dt.
TEST(ElasticRebound, SpeedConservedAndConvergesInDt) {
  const double v = 0.5;
  std::vector<double> errors;
  double default_dt = 0;
  for (int level = 0; level < 4; ++level) {
    SphereSphere setup(1.0, v, 0.0);
    SimulationSettings settings;
    {
      Simulation probe(setup.scene);
      default_dt = probe.time_step();
    }
    settings.time_step = default_dt / (1 << level);
    Simulation sim(setup.scene, settings);
    EXPECT_EQ(sim.physics().damping, false);
    // Touching at t = 0: run until apart, then compare speeds.
    const long max_steps = std::lround(0.01 / sim.time_step());
    long n = 0;
    sim.run_steps(1);
    while (SphereSphere::overlap(sim) > 0 && n++ < max_steps) sim.run_steps(1);
    ASSERT_LT(n, max_steps);
    sim.run_steps(2);
    const double out = SphereSphere::separation_rate(sim);
    const double err = std::fabs(out - v) / v;
    std::printf("elastic rebound dt=%.4e s: relative speed error %.3e\n", sim.time_step(), err);
    errors.push_back(err);
  }
  EXPECT_LT(errors[0], 1e-3);
  for (std::size_t k = 1; k < errors.size(); ++k) EXPECT_LT(errors[k], errors[k - 1]);
  const double order = std::log2(errors[0] / errors[3]) / 3;
  std::printf("elastic rebound: observed order in dt = %.2f\n", order);
  EXPECT_GT(order, 1.5);
  (void)norm3;
}

// Same for the wall, with a gap so the onset phase is arbitrary: the error at
// the default dt must still be below 0.1 %.
TEST(ElasticRebound, WallReboundAtDefaultStep) {
  for (double gap : {0.013, 0.05, 0.11, 0.37}) {
    SphereWall setup(1.0, 0.5, gap * kRadius);
    Simulation sim(setup.scene);
    const ImpactRecord r = record_impact(sim, SphereWall::overlap, SphereWall::separation_rate, 0.01);
    ASSERT_TRUE(r.complete());
    std::printf("elastic wall rebound gap=%.3f r: speed ratio %.6f\n", gap, r.restitution());
    EXPECT_NEAR(r.restitution(), 1.0, 1e-3);
  }
}

}  // namespace
}  // namespace talus::test
