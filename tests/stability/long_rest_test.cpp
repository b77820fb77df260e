// Long rest (tests/stability/README.md): a settled pile of three rounded
// cubes (two on the base, one bridging them, with friction) kept for 1e6
// steps at the automatic dt (1.6 s) does not creep or gain energy:
//   - kinetic energy stays below 1e-12 m g d (m one cube, d its edge);
//   - no grain drifts more than 1e-6 d from where it settled;
//   - the mechanical energy (kinetic + potential + elastic) does not rise
//     by more than 1e-12 m g d;
//   - every orientation stays a unit quaternion to 1e-12.
#include "tests/polyhedra/polyhedra_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

namespace talus::test {
namespace {

constexpr double kG = 9.81, kD = 0.01, kR = 0.001;

TEST(LongRest, ASettledPileKeptForAMillionStepsDoesNotCreep) {
  const double kn = 1e6 * kDensity * kG * kD * kD;
  const Material m = make_material(kn, 0.5 * kn, 0.5, 0.5);
  SceneDescription scene = open_scene({0, 0, -kG}, 0.05);
  scene.materials = {m};
  scene.walls = {base_wall(m)};
  const double gap = 0.004;
  add_cube(scene, kD, kR, {-(kD + gap) / 2, 0, kD / 2});
  add_cube(scene, kD, kR, {(kD + gap) / 2, 0, kD / 2});
  add_cube(scene, kD, kR, {0.0005, 0, 1.5 * kD});
  SimulationSettings s;
  BuiltStep built = make_step_engine(scene, s);
  StepEngine& engine = *built.engine;
  const double mgd = scene.grains[0].mass * kG * kD;

  // Settle (placed just touching, the cubes sink onto their springs):
  // until the kinetic energy is below 1e-14 m g d.
  long settle = 0;
  do {
    engine.advance(5000);
    settle += 5000;
  } while (engine.energy().kinetic() > 1e-14 * mgd && settle < 400000);
  const EnergyReport rest = engine.energy();
  const HostState settled = host_state(engine);
  std::printf("settled after %ld steps (dt %.3e s): kinetic %.3e J = %.2e m g d, %d pair + %d wall contacts\n", settle,
              built.time_step, rest.kinetic(), rest.kinetic() / mgd, rest.pair_contacts, rest.wall_contacts);
  ASSERT_LT(rest.kinetic(), 1e-14 * mgd) << "the pile did not settle";
  ASSERT_EQ(rest.pair_contacts, 2);

  const long steps = 1000000, every = 50000;
  double peak_kinetic = 0, energy_rise = 0, drift = 0, unit_error = 0;
  for (long done = 0; done < steps; done += every) {
    engine.advance(every);
    const EnergyReport r = engine.energy();
    peak_kinetic = std::max(peak_kinetic, r.kinetic());
    energy_rise = std::max(energy_rise, r.mechanical() - rest.mechanical());
    const HostState h = host_state(engine);
    for (std::size_t i = 0; i < h.position.size(); ++i) {
      drift = std::max(drift, (h.position[i] - settled.position[i]).norm());
      unit_error = std::max(unit_error, std::fabs(h.orientation[i].norm() - 1));
    }
  }
  std::printf("after 1e6 more steps: peak kinetic %.2e m g d, energy rise %.2e m g d, drift %.2e d, |q| - 1 %.1e\n",
              peak_kinetic / mgd, energy_rise / mgd, drift / kD, unit_error);
  EXPECT_LT(peak_kinetic, 1e-12 * mgd);
  EXPECT_LT(drift, 1e-6 * kD);
  EXPECT_LT(energy_rise, 1e-12 * mgd);
  EXPECT_LT(unit_error, 1e-12);
}

}  // namespace
}  // namespace talus::test
