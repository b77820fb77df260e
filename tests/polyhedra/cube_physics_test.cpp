// Rounded cubes under gravity through the polyhedral step, against statics
// and the sliding-block solution:
//  * face-down on the base: the 4 vertex–plane contacts carry m g, the cube
//    does not drift or turn;
//  * on an incline (gravity tilted by theta): sticks for tan(theta) < mu,
//    slides with a = g (sin theta - mu cos theta) above it;
//  * two cubes face to face on the base: the upper one's weight is carried
//    at the static overlap W / (4 Kn) without sinking.
#include "polyhedra_helpers.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace talus::test {
namespace {

constexpr double kEdge = 0.01, kR = 0.0005;
constexpr double kG = 9.81;
constexpr double kGrainStiffness = 1e4;
constexpr double kPairStiffness = kGrainStiffness / 2;  // grain-grain and grain-wall alike (same materials)
constexpr double kDt = 1e-5;
constexpr double kMu = 0.4;

Material grain_material(double mu) { return make_material(kGrainStiffness, 0.5 * kGrainStiffness, 0.2, mu); }

SimulationSettings settings() {
  SimulationSettings s;
  s.time_step = kDt;
  return s;
}

// A cube resting on the base with its faces axis-aligned; the core's lowest
// face is at z = r (touching, no overlap).
int add_resting_cube(SceneDescription& scene, double edge, double z_bottom = 0) {
  return add_cube(scene, edge, kR, {0, 0, z_bottom + edge / 2});
}

double rotation_angle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b);
}

TEST(CubePhysics, RestsFaceDownWithWeightOnFourVertices) {
  SceneDescription scene = open_scene({0, 0, -kG});
  scene.materials = {grain_material(kMu)};
  scene.walls = {base_wall(grain_material(kMu))};
  add_resting_cube(scene, kEdge);
  const double m = scene.grains[0].mass;
  auto engine = make_step_engine(scene, settings()).engine;
  engine->advance(5000);  // 0.05 s: about 20 contact periods, damped
  const HostState settled = host_state(*engine);
  EXPECT_NEAR(settled.force[0].z(), m * kG, 1e-6 * m * kG);
  EXPECT_NEAR(settled.force[0].head<2>().norm(), 0, 1e-9 * m * kG);
  EXPECT_NEAR(settled.torque[0].norm(), 0, 1e-9 * m * kG * kEdge);
  const EnergyReport r = engine->energy();
  EXPECT_EQ(r.wall_contacts, 1);
  EXPECT_NEAR(r.max_overlap, m * kG / (4 * kPairStiffness), 1e-6 * r.max_overlap);  // equal share per vertex
  engine->advance(20000);  // 0.2 s more: no drift, no rotation
  const HostState later = host_state(*engine);
  EXPECT_LT((later.position[0] - settled.position[0]).norm(), 1e-12);
  EXPECT_LT(rotation_angle(later.orientation[0], settled.orientation[0]), 1e-10);
  EXPECT_NEAR(later.force[0].z(), m * kG, 1e-9 * m * kG);
  EXPECT_LT(later.velocity[0].norm(), 1e-9);
}

// Gravity tilted by theta about y (the base plane is the incline).
struct InclineRun {
  double x_settled, x_end;  // down-slope position at t1 and t2
  double v1, v2;            // down-slope velocity at t1 and t2
  double t1, t2;
};

InclineRun run_incline(double theta) {
  SceneDescription scene = open_scene({kG * std::sin(theta), 0, -kG * std::cos(theta)});
  scene.materials = {grain_material(kMu)};
  scene.walls = {base_wall(grain_material(kMu))};
  add_resting_cube(scene, kEdge);
  auto engine = make_step_engine(scene, settings()).engine;
  InclineRun run;
  const long n1 = 3000, n2 = 13000;  // t1 = 0.03 s (normal transient damped), t2 = 0.13 s
  engine->advance(n1);
  HostState h = host_state(*engine);
  run.t1 = n1 * kDt;
  run.x_settled = h.position[0].x();
  run.v1 = h.velocity[0].x();
  engine->advance(n2 - n1);
  h = host_state(*engine);
  run.t2 = n2 * kDt;
  run.x_end = h.position[0].x();
  run.v2 = h.velocity[0].x();
  return run;
}

TEST(CubePhysics, SticksOnInclineBelowFrictionAngle) {
  const double theta = 15 * kPi / 180;  // tan = 0.268 < mu = 0.4
  const InclineRun run = run_incline(theta);
  // Stuck: once the normal transient has loaded the contacts (t1; while the
  // normal force builds up from zero the cone is narrow and it slips by a few
  // um), the four tangential springs (Kt in series with the wall's) hold it:
  // it can only oscillate about the elastic deflection x_el = m g sin(theta)
  // / (4 Kt) (no tangential damping), so between t1 and t2 it moves by less
  // than 2 x_el; sliding at g (sin - mu cos) would cover about 7 mm.
  const double kt_pair = 0.5 * (0.5 * kGrainStiffness);
  const double mass = 2650 * (std::pow(kEdge - 2 * kR, 3) + 6 * std::pow(kEdge - 2 * kR, 2) * kR +
                              3 * kPi * kR * kR * (kEdge - 2 * kR) + 4.0 / 3 * kPi * std::pow(kR, 3));
  const double x_el = mass * kG * std::sin(theta) / (4 * kt_pair);
  EXPECT_LT(std::fabs(run.x_end - run.x_settled), 2 * x_el);
  EXPECT_LT(std::fabs(run.x_end), 5e-6);
  EXPECT_LT(std::fabs(run.v2), 2 * x_el * std::sqrt(4 * kt_pair / mass));
}

TEST(CubePhysics, SlidesOnInclineAboveFrictionAngle) {
  const double theta = 30 * kPi / 180;  // tan = 0.577 > mu = 0.4
  const InclineRun run = run_incline(theta);
  const double expected = kG * (std::sin(theta) - kMu * std::cos(theta));
  const double measured = (run.v2 - run.v1) / (run.t2 - run.t1);
  EXPECT_NEAR(measured, expected, 0.01 * expected);
  std::printf("incline 30 deg: a = %.6f m/s^2, theory %.6f (rel. error %.2e)\n", measured, expected,
              measured / expected - 1);
  // Position agrees with the same constant acceleration.
  const double dt = run.t2 - run.t1;
  EXPECT_NEAR(run.x_end - run.x_settled, run.v1 * dt + 0.5 * expected * dt * dt, 0.01 * 0.5 * expected * dt * dt);
}

// Upper cube on a lower cube on the base, faces aligned. Returns the
// overlap between the two cubes from their positions (2 r - core gap) at
// two times, and the force on the upper cube.
struct StackRun {
  double overlap_settled, overlap_late;
  double force_upper;
  double weight_upper;
};

StackRun run_stack(double lower_edge, double upper_edge, double upper_density) {
  SceneDescription scene = open_scene({0, 0, -kG});
  scene.materials = {grain_material(kMu)};
  scene.walls = {base_wall(grain_material(kMu))};
  const int lower = add_resting_cube(scene, lower_edge);
  const int upper = add_cube(scene, upper_edge, kR, {0, 0, lower_edge + upper_edge / 2},
                             Eigen::Quaterniond::Identity(), 0, upper_density);
  auto engine = make_step_engine(scene, settings()).engine;
  const double half_lower = lower_edge / 2 - kR, half_upper = upper_edge / 2 - kR;
  auto overlap = [&](const HostState& h) {
    const double gap = h.position[upper].z() - h.position[lower].z() - half_lower - half_upper;
    return 2 * kR - gap;
  };
  StackRun run;
  engine->advance(10000);  // 0.1 s: the heavy upper cube's transient decays to < 1e-6
  HostState h = host_state(*engine);
  run.overlap_settled = overlap(h);
  engine->advance(10000);
  h = host_state(*engine);
  run.overlap_late = overlap(h);
  run.force_upper = h.force[upper].z();
  run.weight_upper = scene.grains[upper].mass * kG;
  return run;
}

// The upper cube is smaller: its 4 bottom corners lie inside the lower
// cube's top face (4 V–F contacts, no edge or other corner within reach).
TEST(CubePhysics, SmallerCubeOnCubeCarriesLoadAtStaticOverlap) {
  const StackRun run = run_stack(kEdge, 0.8 * kEdge, 10 * kDensity);
  const double expected = run.weight_upper / (4 * kPairStiffness);
  EXPECT_NEAR(run.force_upper, run.weight_upper, 1e-6 * run.weight_upper);
  EXPECT_NEAR(run.overlap_settled, expected, 1e-4 * expected);  // transient still decaying at 0.1 s
  EXPECT_NEAR(run.overlap_late, expected, 1e-9 * expected) << "the upper cube sinks";
}

// Equal cubes, faces exactly aligned: the contact region is the whole face;
// its 4 corners are contacts, each owned by exactly one feature pair, so the
// weight is again carried by 4 springs.
TEST(CubePhysics, EqualCubesFaceToFaceCarryLoadAtStaticOverlap) {
  const StackRun run = run_stack(kEdge, kEdge, 10 * kDensity);
  const double expected = run.weight_upper / (4 * kPairStiffness);
  EXPECT_NEAR(run.force_upper, run.weight_upper, 1e-6 * run.weight_upper);
  EXPECT_NEAR(run.overlap_settled, expected, 1e-4 * expected);  // transient still decaying at 0.1 s
  EXPECT_NEAR(run.overlap_late, expected, 1e-9 * expected) << "the upper cube sinks";
}

}  // namespace
}  // namespace talus::test
