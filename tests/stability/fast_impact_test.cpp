// Fast impacts (tests/stability/README.md): a rounded cube at 10 m/s lands
// corner first on the base, and on a stack of cubes, at the automatic time
// step; an explicit dt that the fastest impact could go through is refused.
//
// Cube: outer edge d = 1 cm, sphero-radius r = 1 mm, Kn = 1e6 rho g d^2 (the
// paper-equivalent stiffness, docs/contact_model.md), so one vertex contact
// (Kn / 2 in series with the base) stops it within v sqrt(m / (Kn / 2)) =
// 0.45 r. Criteria: no core reaches the base or another core (every overlap
// stays below the sphero-radius it may use up: r on the base, 2 r between
// cubes), the deepest overlap stays within core::impact_bound's depth, the
// stack keeps its order, nothing gains energy (kinetic + elastic + potential
// never exceeds the start's by more than 1e-3 of the impact's kinetic
// energy), and the cube rebounds.
#include "tests/polyhedra/polyhedra_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

namespace talus::test {
namespace {

constexpr double kG = 9.81, kD = 0.01, kR = 0.001, kSpeed = 10.0;
const double kKn = 1e6 * kDensity * kG * kD * kD;

Eigen::Quaterniond corner_down() {
  return Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX())) *
         Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(0, 0, -1));
}

SceneDescription impact_scene(const Material& m) {
  SceneDescription scene = open_scene({0, 0, -kG}, 0.1);
  scene.domain_lo[2] = -0.01;
  scene.materials = {m};
  scene.walls = {base_wall(m)};
  return scene;
}

// Lowest point of the grain's core (its vertices) at the engine's pose.
double lowest_core_z(const SceneDescription& scene, const HostState& h, int grain) {
  double low = INFINITY;
  for (const auto& v : scene.shapes[scene.grains[grain].shape_id].vertices)
    low = std::min(low, (h.position[grain] + h.orientation[grain] * v).z());
  return low;
}

// Moves a grain vertically so that its lowest core vertex is at height z.
void lift_core_to(SceneDescription& scene, int grain, double z) {
  double low = INFINITY;
  for (const auto& v : world_vertices(scene, grain)) low = std::min(low, v.z());
  translate(scene, grain, {0, 0, z - low});
}

struct ImpactRecord {
  double max_overlap = 0;       // deepest contact overlap seen
  double max_energy_gain = 0;   // largest rise of the total mechanical energy over its start
  double lowest_core = INFINITY;
  bool order_kept = true;       // grain centres keep their order in z
  double final_vz = 0;          // of the falling grain
};

// Steps `steps` at the engine's dt, sampling every `every`.
ImpactRecord run_impact(const SceneDescription& scene, int falling, long steps, long every) {
  SimulationSettings s;  // time_step 0: the automatic step
  BuiltStep built = make_step_engine(scene, s);
  std::printf("dt %.3e s (impact limit %.3e s, depth bound %.3e m = %.2f r)\n", built.time_step,
              time_step_bounds(scene).impact.time_step_limit, time_step_bounds(scene).impact.depth,
              time_step_bounds(scene).impact.depth / kR);
  auto& engine = *built.engine;
  const double start = engine.energy().mechanical();
  ImpactRecord rec;
  for (long done = 0; done < steps; done += every) {
    engine.advance(every);
    const EnergyReport r = engine.energy();
    rec.max_overlap = std::max(rec.max_overlap, r.max_overlap);
    rec.max_energy_gain = std::max(rec.max_energy_gain, r.mechanical() - start);
    const HostState h = host_state(engine);
    for (std::size_t i = 0; i < h.position.size(); ++i) {
      rec.lowest_core = std::min(rec.lowest_core, lowest_core_z(scene, h, static_cast<int>(i)));
      if (i > 0 && h.position[i].z() <= h.position[i - 1].z()) rec.order_kept = false;
    }
    rec.final_vz = h.velocity[falling].z();
  }
  std::printf("%ld steps: %ld rebuilds, %ld feature listings, %ld exact evaluations\n", steps, engine.rebuild_count(),
              engine.contact_work().feature_listings, engine.contact_work().exact_evaluations);
  return rec;
}

TEST(FastImpact, CubeAtTenMetresPerSecondOntoTheBaseDoesNotPassThrough) {
  const Material m = make_material(kKn, 0.5 * kKn, 0.5, 0.4);
  SceneDescription scene = impact_scene(m);
  const int cube = add_cube(scene, kD, kR, {0, 0, 0.02}, corner_down());
  scene.grains[cube].velocity = {0, 0, -kSpeed};
  // Lowest vertex 0.2 mm above the contact's reach: contact within a few steps.
  lift_core_to(scene, cube, kR + 2e-4);
  const ImpactBound bound = time_step_bounds(scene).impact;
  ASSERT_FALSE(bound.too_soft());
  const ImpactRecord rec = run_impact(scene, cube, 6000, 20);
  std::printf("onto the base: max overlap %.3e m = %.3f r (bound %.3f r), lowest core %.3e m, energy gain %.2e J, "
              "final vz %.3f m/s\n",
              rec.max_overlap, rec.max_overlap / kR, bound.depth / kR, rec.lowest_core, rec.max_energy_gain,
              rec.final_vz);
  EXPECT_GT(rec.lowest_core, 0.0) << "the core reached the base";
  EXPECT_LT(rec.max_overlap, kR);
  EXPECT_LE(rec.max_overlap, bound.depth);
  const double impact_energy = 0.5 * scene.grains[cube].mass * kSpeed * kSpeed;
  EXPECT_LT(rec.max_energy_gain, 1e-3 * impact_energy);
  EXPECT_GT(rec.final_vz, 0.0) << "no rebound";
}

TEST(FastImpact, CubeAtTenMetresPerSecondOntoAStackDoesNotPassThrough) {
  const Material m = make_material(kKn, 0.5 * kKn, 0.5, 0.4);
  SceneDescription scene = impact_scene(m);
  // Three face-down cubes stacked on the base, just touching, then the
  // corner-down cube 0.2 mm above the top face.
  for (int k = 0; k < 3; ++k) add_cube(scene, kD, kR, {0, 0, kD / 2 + k * kD});
  const int cube = add_cube(scene, kD, kR, {0.001, -0.001, 0.05}, corner_down());
  scene.grains[cube].velocity = {0, 0, -kSpeed};
  const double top_core = 3 * kD - kR;  // the top cube's core face
  lift_core_to(scene, cube, top_core + 2 * kR + 2e-4);
  const ImpactBound bound = time_step_bounds(scene).impact;
  ASSERT_FALSE(bound.too_soft());
  const ImpactRecord rec = run_impact(scene, cube, 8000, 20);
  std::printf("onto the stack: max overlap %.3e m = %.3f r (bound %.3f r), order kept %d, energy gain %.2e J, "
              "final vz %.3f m/s\n",
              rec.max_overlap, rec.max_overlap / kR, bound.depth / kR, rec.order_kept, rec.max_energy_gain,
              rec.final_vz);
  EXPECT_TRUE(rec.order_kept) << "a cube passed through another";
  EXPECT_GT(rec.lowest_core, 0.0);
  EXPECT_LT(rec.max_overlap, 2 * kR);
  EXPECT_LE(rec.max_overlap, bound.depth);
  const double impact_energy = 0.5 * scene.grains[cube].mass * kSpeed * kSpeed;
  EXPECT_LT(rec.max_energy_gain, 1e-3 * impact_energy);
}

// Speed chosen so that one contact's depth is 0.8 r: the automatic dt holds
// it, and an explicit dt with speed x dt > r - depth is refused, naming the
// largest accepted one; at that largest dt the core still stays off the base.
TEST(FastImpact, AnExplicitDtThatWouldLetItPassIsRefused) {
  const Material m = make_material(kKn, 0.5 * kKn, 1.0, 0.0);
  SceneDescription scene = impact_scene(m);
  scene.gravity = {0, 0, 0};
  const int cube = add_cube(scene, kD, kR, {0, 0, 0.02}, corner_down());
  const double pair_k = 0.5 * kKn, mass = scene.grains[cube].mass;
  const double speed = 0.8 * kR / std::sqrt(mass / pair_k);
  scene.grains[cube].velocity = {0, 0, -speed};
  lift_core_to(scene, cube, kR + 1e-6);
  const ImpactBound bound = time_step_bounds(scene).impact;
  ASSERT_FALSE(bound.too_soft());
  EXPECT_NEAR(bound.depth / kR, 0.8, 1e-9);
  const double limit = bound.time_step_limit;
  EXPECT_NEAR(limit, (kR - bound.depth) / speed, 1e-12 * limit);
  ASSERT_LT(limit, time_step_bounds(scene).stability_limit) << "the case must reach the impact check";

  SimulationSettings s;
  s.time_step = 1.5 * limit;
  try {
    make_step_engine(scene, s);
    ADD_FAILURE() << "dt = 1.5 x the impact limit was accepted";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    std::printf("refused: %s\n", what.c_str());
    char expected[64];
    std::snprintf(expected, sizeof expected, "give at most %g s", limit);
    EXPECT_NE(what.find(expected), std::string::npos) << what;
  }

  s.time_step = limit;
  auto engine = make_step_engine(scene, s).engine;
  double max_overlap = 0, lowest = INFINITY;
  const long steps = static_cast<long>(4 * kR / (speed * limit)) + 10;
  for (long k = 0; k < steps; ++k) {
    engine->advance(1);
    max_overlap = std::max(max_overlap, engine->energy().max_overlap);
    lowest = std::min(lowest, lowest_core_z(scene, host_state(*engine), cube));
  }
  std::printf("at the limit dt %.3e s: max overlap %.3f r, lowest core %.3e m\n", limit, max_overlap / kR, lowest);
  EXPECT_LT(max_overlap, kR);
  EXPECT_GT(lowest, 0.0);
}

// Convergence in dt: an elastic cube (e = 1, no friction, no gravity) lands
// face down at 1 m/s on four vertex springs and must leave at 1 m/s. The
// error of the rebound speed falls at second order as dt halves (velocity
// Verlet; the contact's start and end fall between steps): observed order
// over dt = T/10 ... T/80 (T = sqrt(m / Kn)) above 1.5.
TEST(FastImpact, ElasticCubeReboundConvergesAtSecondOrderInDt) {
  const Material m = make_material(kKn, 0, 1.0, 0.0);
  const double speed = 1.0;
  std::vector<double> errors;
  for (const double fraction : {0.1, 0.05, 0.025, 0.0125}) {
    // The error depends on where the contact's start falls between steps:
    // its rms over four starting gaps a quarter step apart.
    double sum2 = 0;
    for (int phase = 0; phase < 4; ++phase) {
      SceneDescription scene = impact_scene(m);
      scene.gravity = {0, 0, 0};
      const int cube = add_cube(scene, kD, kR, {0, 0, 0.02});
      const double period = std::sqrt(scene.grains[cube].mass / kKn);
      lift_core_to(scene, cube, kR + 3e-5 + 0.25 * phase * speed * fraction * period);
      scene.grains[cube].velocity = {0, 0, -speed};
      SimulationSettings s;
      s.time_step = fraction * period;
      auto engine = make_step_engine(scene, s).engine;
      // In contact for about pi sqrt(m / (4 Kn / 2)) < 3 T; 30 T covers it.
      engine->advance(static_cast<long>(30 / fraction));
      ASSERT_EQ(engine->energy().wall_contacts, 0) << "still in contact";
      const double error = host_state(*engine).velocity[cube].norm() - speed;
      sum2 += error * error;
    }
    errors.push_back(std::sqrt(sum2 / 4));
    std::printf("dt = %.4f T: rms error of the rebound speed %.3e m/s\n", fraction, errors.back());
  }
  const double order = std::log2(errors[0] / errors[3]) / 3;
  std::printf("elastic cube rebound: observed order in dt %.2f\n", order);
  EXPECT_GT(order, 1.5);
  EXPECT_LT(errors[3], 1e-4 * speed);
}

}  // namespace
}  // namespace talus::test
