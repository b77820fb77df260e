// Stability suite: awkward shapes and sizes under gravity on the base plane,
// stepped at the automatic time step (SimulationSettings' time_step = 0:
// 0.05 sqrt(m_min / Kn_max), docs/time_step.md, or lower where the engine
// lowers it). That rule is set by one contact on the lightest grain; these
// grains carry several contacts at once (eight vertex springs where a
// sliver's two faces both touch), long lever arms, or a load 1000 times their
// weight.
//
// Material (grains and base): Kn = 1e4 N/m, Kt = Kn / 2, restitution 0.2,
// friction 0.4, density 2650 kg/m^3.
//
// Criteria, checked every kSample steps:
//  - finite: energies, and every grain's position, velocity, force, torque;
//  - energy bounded: kinetic + elastic <= 1.01 (kinetic + elastic at the
//    start + the work gravity has done since, max(0, U0 - U));
//  - contacts working: deepest overlap below the smallest sphero-radius;
//  - at rest within the stated time: every grain's translational kinetic
//    energy below 1e-6 m g L (L its largest outer size) and the total
//    kinetic energy below 1e-6 sum m g L, at every sample for kHold (longer
//    than the slowest bounce here, the 1 cm cube's 3 ms, so a turning point
//    is not taken for rest).
#include "tests/polyhedra/polyhedra_helpers.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace talus::test {
namespace {

constexpr double kG = 9.81;
constexpr double kKn = 1e4;
constexpr long kSample = 200;
constexpr double kHold = 0.005;  // s

Material material() { return make_material(kKn, 0.5 * kKn, 0.2, 0.4); }

SceneDescription base_scene() {
  SceneDescription scene = open_scene({0, 0, -kG}, 0.05);
  scene.domain_lo[2] = -0.005;
  scene.domain_hi[2] = 0.03;
  scene.materials = {material()};
  scene.walls = {base_wall(material())};
  return scene;
}

// Lowest point of a grain (its lowest core vertex less the sphero-radius).
double lowest_point(const SceneDescription& scene, int g) {
  double low = INFINITY;
  for (const auto& v : world_vertices(scene, g)) low = std::min(low, v.z());
  return low - scene.shapes[scene.grains[g].shape_id].sphero_radius;
}

struct Box {
  double a, b, c;  // outer edges, m
  double r;        // sphero-radius, m
};

// A rounded box turned by q, centred over (x, y), its lowest point `gap`
// above z_floor. Returns the grain index.
int add_box(SceneDescription& scene, const Box& box, const Eigen::Quaterniond& q, double x, double y, double gap,
            double z_floor = 0) {
  const int g = add_grain(scene, core::make_box_shape(box.a - 2 * box.r, box.b - 2 * box.r, box.c - 2 * box.r, box.r),
                          kDensity, 0, {x, y, 0.02}, to_array(q));
  translate(scene, g, {0, 0, z_floor + gap - lowest_point(scene, g)});
  return g;
}

const Eigen::Quaterniond kTilt = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())) *
                                 Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()));

struct Run {
  double dt = 0, rule = 0, stability_limit = 0;  // chosen dt, 0.05 sqrt(m_min / Kn_max), one contact's limit
  long steps = 0;
  double rest_time = -1;     // s; -1: not at rest
  double worst_energy = 0;   // largest (kinetic + elastic) / available
  double worst_overlap = 0;  // largest max_overlap / smallest sphero-radius
  bool finite = true;
};

bool finite_state(const HostState& h) {
  for (std::size_t i = 0; i < h.position.size(); ++i)
    if (!h.position[i].allFinite() || !h.velocity[i].allFinite() || !h.force[i].allFinite() || !h.torque[i].allFinite())
      return false;
  return true;
}

Run settle(const SceneDescription& scene, const std::vector<double>& sizes, double max_time) {
  auto built = make_step_engine(scene, SimulationSettings{});
  StepEngine& engine = *built.engine;
  Run run;
  run.dt = built.time_step;
  run.rule = 0.05 * time_step_bounds(scene).time_scale;
  run.stability_limit = built.stability_limit;
  double r_min = INFINITY, rest_total = 0;
  for (const auto& s : scene.shapes) r_min = std::min(r_min, s.sphero_radius);
  for (std::size_t i = 0; i < scene.grains.size(); ++i) rest_total += 1e-6 * scene.grains[i].mass * kG * sizes[i];
  const EnergyReport start = engine.energy();
  const long max_steps = static_cast<long>((max_time + kHold) / run.dt);
  double since = -1;  // start of the current run of samples at rest
  while (run.steps < max_steps) {
    engine.advance(kSample);
    run.steps += kSample;
    const EnergyReport e = engine.energy();
    const HostState h = host_state(engine);
    run.finite = run.finite && finite_state(h) && std::isfinite(e.kinetic()) && std::isfinite(e.elastic);
    if (!run.finite) break;
    const double available =
        start.kinetic() + start.elastic +
        std::max(0.0, static_cast<double>(start.gravitational_potential - e.gravitational_potential));
    run.worst_energy = std::max(run.worst_energy, (e.kinetic() + e.elastic) / available);
    run.worst_overlap = std::max(run.worst_overlap, e.max_overlap / r_min);
    bool rest = e.kinetic() < rest_total;
    for (std::size_t i = 0; i < scene.grains.size(); ++i)
      rest = rest &&
             0.5 * scene.grains[i].mass * h.velocity[i].squaredNorm() < 1e-6 * scene.grains[i].mass * kG * sizes[i];
    if (!rest) {
      since = -1;
    } else if (since < 0) {
      since = run.steps * run.dt;
    } else if (run.steps * run.dt - since >= kHold) {
      run.rest_time = since;
      break;
    }
  }
  return run;
}

void expect_settles(const Run& run, double max_time, const char* what) {
  std::printf(
      "%s: dt %.4g s (rule %.4g s, %.3f of one contact's limit %.4g s), %ld steps run, at rest from t = %.4f s, "
      "(KE + elastic) / available <= %.6f, overlap <= %.4f r_min\n",
      what, run.dt, run.rule, run.dt / run.stability_limit, run.stability_limit, run.steps, run.rest_time,
      run.worst_energy, run.worst_overlap);
  EXPECT_LE(run.dt, run.rule * (1 + 1e-12)) << what;
  EXPECT_TRUE(run.finite) << what;
  EXPECT_LE(run.worst_energy, 1.01) << what;
  EXPECT_LT(run.worst_overlap, 1.0) << what;
  EXPECT_GT(run.rest_time, 0) << what << ": not at rest within " << max_time << " s";
}

TEST(AwkwardShapes, ElongatedBoxDroppedOnTheBaseComesToRest) {
  // An 8:1:1 box (16 x 2 x 2 mm, r = 0.2 mm), tilted by 0.3 rad about y and
  // 0.2 rad about x, dropped from 0.2 mm: lands on a corner, rocks onto its
  // long side. Criteria as in the header; at rest within 0.2 s.
  SceneDescription scene = base_scene();
  add_box(scene, {0.016, 0.002, 0.002, 0.0002}, kTilt, 0, 0, 0.0002);
  expect_settles(settle(scene, {0.016}, 0.2), 0.2, "elongated 8:1:1");
}

TEST(AwkwardShapes, FlatBoxDroppedOnTheBaseComesToRest) {
  // An 8:8:1 box (16 x 16 x 2 mm, r = 0.2 mm), tilted and dropped as above;
  // at rest within 0.2 s (its dt margin: tests/stability/README.md).
  SceneDescription scene = base_scene();
  add_box(scene, {0.016, 0.016, 0.002, 0.0002}, kTilt, 0, 0, 0.0002);
  expect_settles(settle(scene, {0.016}, 0.2), 0.2, "flat 8:8:1");
}

TEST(AwkwardShapes, SliverDroppedOnTheBaseComesToRest) {
  // A sliver: core 7.8 x 7.8 mm and 0.1 um thick (1e-3 r), r = 0.1 mm (8 x
  // 8 x 0.2 mm outside, 40:40:1), tilted and dropped as above. Lying flat,
  // its top and bottom vertices are all within r of the base: eight springs
  // instead of four, which is why its dt margin is the smallest
  // (tests/stability/README.md). At rest within 0.2 s.
  SceneDescription scene = base_scene();
  add_box(scene, {0.008, 0.008, 0.0002 + 1e-7, 0.0001}, kTilt, 0, 0, 0.0002);
  expect_settles(settle(scene, {0.008}, 0.2), 0.2, "sliver 40:40:1");
}

TEST(AwkwardShapes, SmallCubeDroppedOnABigOneComesToRest) {
  // Size ratio 10: a 1 mm cube (r = 0.05 mm), tilted by 0.05 rad about x,
  // dropped from 0.1 mm onto the top face of a 1 cm cube (r = 0.5 mm)
  // resting on the base. The small cube sets dt (m_min). At rest within 0.1 s.
  SceneDescription scene = base_scene();
  add_box(scene, {0.01, 0.01, 0.01, 0.0005}, Eigen::Quaterniond::Identity(), 0, 0, 0);
  add_box(scene, {0.001, 0.001, 0.001, 0.00005}, Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX())),
          0.001, 0.002, 0.0001, 0.01);
  expect_settles(settle(scene, {0.01, 0.001}, 0.1), 0.1, "small cube on a big one");
}

TEST(AwkwardShapes, BigCubeRestingOnASmallOneStaysAtRest) {
  // Size ratio 10 the other way: the 1 cm cube centred on the 1 mm cube,
  // which rests on the base: the smallest, lightest grain (the one that sets
  // dt) squeezed by 1000 times its weight between two four-spring contacts.
  // Placed at the static overlaps (the small cube's four top corners carry
  // the big cube's weight W, its four bottom corners W + w), since a bounce of
  // the big cube is damped only through the small one's reduced mass (zeta
  // about 0.014: 70 ms to settle from a touching release). Criteria as in
  // the header; at rest within 0.05 s.
  SceneDescription scene = base_scene();
  const Box small{0.001, 0.001, 0.001, 0.00005}, big{0.01, 0.01, 0.01, 0.0005};
  const int s = add_box(scene, small, Eigen::Quaterniond::Identity(), 0, 0, 0);
  const int b = add_box(scene, big, Eigen::Quaterniond::Identity(), 0, 0, 0, small.c);
  const double pair = 0.5 * kKn;  // grain-grain and grain-wall alike (one material)
  const double w_small = scene.grains[s].mass * kG, w_big = scene.grains[b].mass * kG;
  const double base_overlap = (w_small + w_big) / (4 * pair), top_overlap = w_big / (4 * pair);
  translate(scene, s, {0, 0, -base_overlap});
  translate(scene, b, {0, 0, -base_overlap - top_overlap});
  expect_settles(settle(scene, {0.001, 0.01}, 0.05), 0.05, "big cube on a small one");
}

}  // namespace
}  // namespace talus::test
