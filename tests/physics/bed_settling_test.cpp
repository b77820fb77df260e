// A bed of 1e4 spheres poured on the base (inside four side walls) comes to
// rest: kinetic energy below a threshold, every grain inside the box and on
// the bed, contacts everywhere. About 15 500 steps (1.6e8 particle-steps):
// the longest test of the physics suite.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/sphere_bed.hpp"
#include "tests/physics/impact_helpers.hpp"

namespace talus::test {
namespace {

TEST(BedSettling, TenThousandSpheresComeToRest) {
  SphereBedSpec spec;
  spec.grain_count = 10000;
  spec.grains_across = 25;
  spec.spacing = 1.04;  // a short pour: the bed drops about 0.6 d
  spec.jitter = 0.015;
  // Soft grains (Kn / (rho g d^2) = 1.9e3; max overlap under the bed's weight
  // about 1 % d) keep the pour within CI time: the automatic dt grows as
  // sqrt(m / Kn).
  spec.grain_material = make_material(200, 2.0 / 7.0 * 200, 0.1, 0.4);
  spec.wall_material = spec.grain_material;
  const SceneDescription scene = make_poured_sphere_bed(spec);
  SimulationSettings settings;
  settings.rest_check_interval = 500;
  Simulation sim(scene, settings);
  const double m = scene.grains[0].mass, d = spec.diameter;
  // Rest: mean kinetic energy per grain below 1e-4 m g d (RMS speed
  // 0.014 sqrt(g d), 2 mm/s). Stricter thresholds take much longer: the last
  // movers are spheres rolling on the surface (no rolling resistance) and
  // undamped tangential springs (the reference law has no tangential damping).
  const double threshold = 1e-4 * spec.grain_count * m * 9.81 * d;
  const AnalysisHook progress{2000, [](const Simulation& s) {
                                const EnergyReport e = s.energy();
                                std::printf("  t=%.4f s kinetic %.3e J max speed %.3e m/s contacts %d + %d\n", s.time(),
                                            e.kinetic(), e.max_speed, e.pair_contacts, e.wall_contacts);
                                std::fflush(stdout);
                              }};
  const bool rested = sim.run_until_rest(threshold, 0.6, {progress});
  const EnergyReport r = sim.energy();
  std::printf("bed: %s after %.3f s (%ld steps, dt %.3e s, %ld rebuilds), kinetic %.3e J (threshold %.3e), "
              "max speed %.3e m/s, %d pair + %d wall contacts, max overlap %.3e d\n",
              rested ? "at rest" : "NOT at rest", sim.time(), sim.step_count(), sim.time_step(),
              sim.pair_list_rebuilds(), r.kinetic(), threshold, r.max_speed, r.pair_contacts, r.wall_contacts,
              r.max_overlap / d);
  EXPECT_TRUE(rested);
  // Overlaps stay small for the soft-contact model to hold; force chains carry
  // several times the mean column weight (16 layers x m g / (Kn / 2) = 0.009 d).
  EXPECT_LT(r.max_overlap, 0.05 * d);
  EXPECT_GT(r.pair_contacts + r.wall_contacts, 2 * spec.grain_count);  // a connected packing
  const double width = spec.grains_across * spec.spacing * d;
  double top = 0;
  for (const auto& g : sim.grains()) {
    EXPECT_GT(g.position[2], 0.4 * d);
    EXPECT_GT(g.position[0], 0.4 * d);
    EXPECT_LT(g.position[0], width - 0.4 * d);
    top = std::max(top, g.position[2]);
  }
  // 16 lattice layers settle lower than they started.
  EXPECT_LT(top, 16 * spec.spacing * d);
}

}  // namespace
}  // namespace talus::test
