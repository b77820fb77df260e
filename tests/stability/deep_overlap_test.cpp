// Stability suite: two grains placed overlapping far beyond a contact's
// working overlap (by r/2, by 1.5 r, with their cores intersecting, with the
// same centre), released without gravity on elastic contacts (restitution 1,
// no friction) and stepped at the automatic time step. The run's watchdog
// (io/watchdog.hpp) is checked at set-up and every kSample steps, as the run
// driver does, on a frame built from the engine's state and touching pairs.
//
// Grains: rounded cubes of outer edge a = 1 cm, sphero-radius r = 0.5 mm,
// grain stiffness 1e4 N/m; and two cells of a small Voronoi packing (cell
// size 2 mm, r = 0.2 mm), placed along (1, 2, 3) at the distance (bisected)
// that gives the wanted deepest overlap.
#include "tests/polyhedra/polyhedra_helpers.hpp"

#include "core/voronoi_packing.hpp"
#include "io/watchdog.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <optional>

namespace talus::test {
namespace {

constexpr double kEdge = 0.01, kR = 0.0005;
constexpr double kGrainStiffness = 1e4;
constexpr long kSample = 10;

Material elastic() { return make_material(kGrainStiffness, 0, 1, 0); }

SimulationSettings automatic_dt() { return SimulationSettings{}; }

io::GrainFrame frame_of(const StepEngine& engine) {
  const HostState h = host_state(engine);
  auto w = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), engine.state().angular_velocity);
  io::GrainFrame f;
  for (std::size_t i = 0; i < h.position.size(); ++i) {
    const Eigen::Vector3d spin = h.orientation[i] * Eigen::Vector3d(w(i).x, w(i).y, w(i).z);  // body -> world
    const Eigen::Quaterniond& q = h.orientation[i];
    f.position.push_back({h.position[i].x(), h.position[i].y(), h.position[i].z()});
    f.velocity.push_back({h.velocity[i].x(), h.velocity[i].y(), h.velocity[i].z()});
    f.angular_velocity.push_back({spin.x(), spin.y(), spin.z()});
    f.orientation.push_back({q.w(), q.x(), q.y(), q.z()});
  }
  for (const PairForceRecord& r : engine.touching_pair_forces()) {
    f.contact_pairs.push_back({r.i, r.j});
    f.contact_forces.push_back({r.force[0], r.force[1], r.force[2]});
  }
  return f;
}

bool finite(const StepEngine& engine) {
  const HostState h = host_state(engine);
  for (std::size_t i = 0; i < h.position.size(); ++i)
    if (!h.position[i].allFinite() || !h.velocity[i].allFinite() || !h.force[i].allFinite() || !h.torque[i].allFinite())
      return false;
  const EnergyReport e = engine.energy();
  return std::isfinite(e.kinetic()) && std::isfinite(e.elastic) && std::isfinite(e.max_overlap);
}

double smallest_sphero_radius(const SceneDescription& scene) {
  double r = INFINITY;
  for (const auto& s : scene.shapes) r = std::min(r, s.sphero_radius);
  return r;
}

struct Outcome {
  bool finite = true;                    // forces and state at set-up and at every sample
  std::optional<io::Instability> found;  // the watchdog's first finding
  long found_at = -1;
  long separated_at = -1;                            // first sample with no touching pair
  double e0 = 0;                                     // elastic energy at set-up, J
  double ke_after = 0;                               // kinetic energy kSample * 10 steps after separation
  double peak = 0;                                   // largest kinetic + elastic energy, J
  double overlap0 = 0;                               // deepest overlap at set-up, m
  Eigen::Vector3d force0 = Eigen::Vector3d::Zero();  // on grain 1 at set-up
};

// Steps up to max_steps; stops kSample * 10 steps after the grains separate,
// or at the watchdog's first finding unless `step_on`.
Outcome run(const SceneDescription& scene, long max_steps, bool step_on = false) {
  auto engine = make_step_engine(scene, automatic_dt()).engine;
  Outcome out;
  const EnergyReport start = engine->energy();
  out.e0 = start.elastic;
  out.overlap0 = start.max_overlap;
  out.force0 = host_state(*engine).force[1];
  const io::Watchdog dog(start, smallest_sphero_radius(scene));
  for (long step = 0; step <= max_steps; step += kSample) {
    if (step > 0) engine->advance(kSample);
    const EnergyReport e = engine->energy();
    out.finite = out.finite && finite(*engine);
    out.peak = std::max(out.peak, static_cast<double>(e.kinetic() + e.elastic));
    if (!out.found) {
      out.found = dog.check(e, [&] { return frame_of(*engine); });
      if (out.found) {
        out.found_at = step;
        if (!step_on) break;
      }
    }
    if (out.separated_at < 0 && e.pair_contacts == 0) out.separated_at = step;
    if (out.separated_at >= 0 && step >= out.separated_at + 10 * kSample) {
      out.ke_after = e.kinetic();
      break;
    }
  }
  return out;
}

SceneDescription cubes(double overlap, const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity(),
                       const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
  SceneDescription scene = open_scene({0, 0, 0}, 0.1);
  scene.materials = {elastic()};
  add_cube(scene, kEdge, kR, {0, 0, 0});
  add_cube(scene, kEdge, kR, Eigen::Vector3d(0, 0, kEdge - overlap) + shift, q);
  return scene;
}

// Two cells of a 3 x 3 x 3 Voronoi packing; `twice`: the first one twice.
SceneDescription voronoi_pair(double distance, bool twice = false) {
  core::PackingParams params;
  params.section = core::CrossSection::square(0.006);
  params.height = 0.006;
  params.cell_size = 0.002;
  params.removal_fraction = 0;
  params.seed = 7;
  core::Packing packing = core::generate_voronoi_packing(params);
  core::Packing two;
  two.grains = {packing.grains[0], packing.grains[twice ? 0 : 1]};
  two.grains[0].position = Eigen::Vector3d::Zero();
  two.grains[1].position = distance * Eigen::Vector3d(1, 2, 3).normalized();
  SceneDescription scene = open_scene({0, 0, 0}, 0.1);
  scene.materials = {elastic()};
  add_voronoi_packing(scene, two, kDensity);
  return scene;
}

// The Voronoi pair at the distance whose deepest overlap is `overlap`.
SceneDescription voronoi_at_overlap(double overlap) {
  double lo = 0, hi = 0.01;
  for (int k = 0; k < 40; ++k) {
    const double mid = 0.5 * (lo + hi);
    const double got = make_step_engine(voronoi_pair(mid), automatic_dt()).engine->energy().max_overlap;
    (got > overlap ? lo : hi) = mid;
  }
  return voronoi_pair(hi);
}

void expect_resolved(const Outcome& o, double r, const char* what) {
  EXPECT_TRUE(o.finite) << what;
  EXPECT_FALSE(o.found) << what << ": " << (o.found ? o.found->what : "");
  ASSERT_GE(o.separated_at, 0) << what << ": still touching";
  EXPECT_LE(o.ke_after, 1.05 * o.e0) << what;
  EXPECT_GE(o.ke_after, 0.95 * o.e0) << what;
  EXPECT_LE(o.peak, 1.05 * o.e0) << what;
  std::printf("%s: overlap %.3f r, separated after %ld steps, KE / E0 = %.6f, peak (KE + elastic) / E0 = %.6f\n", what,
              o.overlap0 / r, o.separated_at, o.ke_after / o.e0, o.peak / o.e0);
}

TEST(DeepOverlap, CubesOverlappingByHalfTheRadiusOrMoreThanItSeparateWithTheirElasticEnergy) {
  // Criterion: face on face (aligned, and twisted by 0.3 rad about the
  // normal) overlapping by r/2 and by 1.5 r: forces and state finite at
  // set-up and every 10 steps, the watchdog silent, the grains apart within
  // 2000 steps, and the kinetic energy after separation within 5 % of the
  // elastic energy E0 at set-up (elastic contacts give it back; the step's
  // error is second order), kinetic + elastic never above 1.05 E0.
  const Eigen::Quaterniond twist(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  expect_resolved(run(cubes(kR / 2), 2000), kR, "cubes r/2");
  expect_resolved(run(cubes(1.5 * kR), 2000), kR, "cubes 1.5 r");
  expect_resolved(run(cubes(kR / 2, twist), 2000), kR, "cubes twisted r/2");
  expect_resolved(run(cubes(1.5 * kR, twist), 2000), kR, "cubes twisted 1.5 r");
}

TEST(DeepOverlap, VoronoiGrainsOverlappingByHalfTheRadiusOrMoreThanItSeparateWithTheirElasticEnergy) {
  // Criterion: as for the cubes, two Voronoi grains (r = 0.2 mm) whose
  // deepest contact overlaps by r/2 and by 1.5 r (a general contact: force
  // and torque off the line of centres).
  const double r = smallest_sphero_radius(voronoi_pair(0));
  expect_resolved(run(voronoi_at_overlap(r / 2), 4000), r, "Voronoi r/2");
  expect_resolved(run(voronoi_at_overlap(1.5 * r), 4000), r, "Voronoi 1.5 r");
}

void expect_reported(const Outcome& o, double r, const char* what) {
  EXPECT_TRUE(o.finite) << what;
  ASSERT_TRUE(o.found) << what << ": overlap " << o.overlap0 / r << " r not reported";
  EXPECT_EQ(o.found_at, 0) << what;
  EXPECT_NE(o.found->what.find("cores meet"), std::string::npos) << what << ": " << o.found->what;
  EXPECT_EQ(o.found->grains, (std::vector<long>{0, 1})) << what;
  std::printf(
      "%s: overlap %.3f r at set-up, |F| = %.4g N, reported: %s; stepped on: %s, peak (KE + elastic) / E0 = "
      "%.3f\n",
      what, o.overlap0 / r, o.force0.norm(), o.found->what.c_str(),
      o.separated_at >= 0 ? "separated" : "still touching", o.peak / o.e0);
}

TEST(DeepOverlap, CoresMeetingAreReportedByTheWatchdogNamingThePair) {
  // Criterion: overlaps beyond 2 r (the cores meet: face on face by 3 r, the
  // same centre turned by 0.7 rad, the same centre shifted by (1, 2, 3) um;
  // Voronoi grains by 3 r, with the same centre, and one grain twice at the
  // same pose): forces finite at set-up, the watchdog reports "cores meet" at
  // set-up naming grains 0 and 1, and, stepped on regardless for 2000 steps,
  // the state stays finite.
  const Eigen::Quaterniond turned(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
  expect_reported(run(cubes(3 * kR), 2000, true), kR, "cubes 3 r");
  expect_reported(run(cubes(kEdge, turned), 2000, true), kR, "cubes same centre, turned");
  expect_reported(run(cubes(kEdge, Eigen::Quaterniond::Identity(), {1e-6, 2e-6, 3e-6}), 2000, true), kR,
                  "cubes same centre + 1 um");
  const double r = smallest_sphero_radius(voronoi_pair(0));
  expect_reported(run(voronoi_at_overlap(3 * r), 2000, true), r, "Voronoi 3 r");
  expect_reported(run(voronoi_pair(0), 2000, true), r, "Voronoi same centre");
  expect_reported(run(voronoi_pair(0, true), 2000, true), r, "Voronoi grain twice");
}

TEST(DeepOverlap, ExactlyCoincidentCubesStayPutWithZeroForce) {
  // Two equal cubes at the same pose: every feature pair at core distance 0,
  // overlap exactly 2 r, forces cancelling by symmetry. Criterion: finite,
  // net force and torque below 1e-12 Kn r, no kinetic energy over 2000 steps,
  // the deepest overlap at least 2 r (1 - 1e-12), and the watchdog (overlap
  // >= 2 r: cores touching) reports it naming grains 0 and 1 (with > it
  // stayed silent and the grains sat inside each other unreported).
  const Outcome o = run(cubes(kEdge), 2000, true);
  EXPECT_TRUE(o.finite);
  EXPECT_LT(o.force0.norm(), 1e-12 * kGrainStiffness * kR);
  EXPECT_GE(o.overlap0, 2 * kR * (1 - 1e-12));
  EXPECT_LT(o.separated_at, 0);
  EXPECT_LE(o.peak, o.e0 * (1 + 1e-12));
  ASSERT_TRUE(o.found) << "two coincident grains went unreported";
  EXPECT_EQ(o.found->grains, (std::vector<long>{0, 1}));
  auto engine = make_step_engine(cubes(kEdge), automatic_dt()).engine;
  engine->advance(2000);
  const HostState h = host_state(*engine);
  EXPECT_LT(h.torque[1].norm(), 1e-12 * kGrainStiffness * kR * kEdge);
  EXPECT_EQ(engine->energy().kinetic(), 0.0);
  std::printf("coincident cubes: overlap / 2 r - 1 = %.3g, |F| = %.3g N, elastic %.4g J, watchdog %s\n",
              o.overlap0 / (2 * kR) - 1, o.force0.norm(), o.e0, o.found ? o.found->what.c_str() : "silent");
}

}  // namespace
}  // namespace talus::test
