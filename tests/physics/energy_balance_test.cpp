// The energy balance closes: kinetic + potential + elastic + dissipated stays
// at its initial value, to the integrator's O(dt^2) error, in a damped,
// frictional, spinning collision and in a small pile poured under gravity.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/sphere_bed.hpp"
#include "tests/physics/impact_helpers.hpp"

namespace talus::test {
namespace {

TEST(EnergyBalance, DampedFrictionalCollision) {
  SceneDescription scene = open_scene();
  scene.materials = {make_material(kStiffness, 2.0 / 7.0 * kStiffness, 0.5, 0.3)};
  // Off-centre approach with spin on one grain: normal and tangential loading,
  // stick then slip.
  add_sphere(scene, {-1.1 * kRadius, -0.4 * kRadius, 0}, kRadius, kDensity, 0, {0.4, 0.05, 0}, {0, 0, 3000});
  add_sphere(scene, {1.1 * kRadius, 0.4 * kRadius, 0}, kRadius, kDensity, 0, {-0.4, 0, 0.02});
  Simulation sim(scene);
  const EnergyReport start = sim.energy();
  double worst = 0;
  const AnalysisHook check{20, [&](const Simulation& s) {
                             const EnergyReport r = s.energy();
                             worst = std::max(worst, std::fabs(r.total() - start.total()) / start.total());
                           }};
  sim.run_for(1.5e-3, {check});
  const EnergyReport end = sim.energy();
  std::printf("collision: E0=%.6e J, kinetic end %.6e, damping %.6e, friction %.6e, worst imbalance %.2e of E0\n",
              start.total(), end.kinetic(), end.dissipated_damping, end.dissipated_friction, worst);
  EXPECT_GT(end.dissipated_damping, 0.05 * start.total());
  EXPECT_GT(end.dissipated_friction, 0.001 * start.total());
  EXPECT_EQ(end.pair_contacts, 0);  // apart again
  EXPECT_LT(worst, 5e-4);
}

TEST(EnergyBalance, PouredPileWithWalls) {
  SphereBedSpec spec;
  spec.grain_count = 300;
  spec.grains_across = 6;
  spec.grain_material = make_material(1e3, 2.0 / 7.0 * 1e3, 0.3, 0.4);
  spec.wall_material = spec.grain_material;
  Simulation sim(make_poured_sphere_bed(spec));
  EXPECT_EQ(sim.physics_name(), "spheres+friction+damping+walls+energy");
  const EnergyReport start = sim.energy();
  sim.run_for(0.05);
  const EnergyReport end = sim.energy();
  const double lost = end.dissipated_damping + end.dissipated_friction;
  const double imbalance = end.total() - start.total();
  std::printf("pile: potential drop %.4e J, dissipated %.4e J (damping %.4e, friction %.4e), kinetic %.3e, "
              "elastic %.3e, imbalance %.3e J (%.2e of dissipated), contacts %d + %d wall\n",
              start.gravitational_potential - end.gravitational_potential, lost, end.dissipated_damping,
              end.dissipated_friction, end.kinetic(), end.elastic, imbalance, imbalance / lost, end.pair_contacts,
              end.wall_contacts);
  EXPECT_GT(lost, 0);
  EXPECT_LT(std::fabs(imbalance), 5e-3 * lost);
}

}  // namespace
}  // namespace talus::test
