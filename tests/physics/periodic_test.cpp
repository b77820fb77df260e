// Periodic boundaries (docs/periodic_boundaries.md) through the engine: a
// pair across the boundary against the same pair inside the box, momentum
// of periodic slabs of spheres and of sphero-polyhedra whose grains cross
// the boundary, and the gravitational potential of a grain falling along a
// periodic axis.
#include <gtest/gtest.h>

#include <Kokkos_Core.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <utility>
#include <vector>

#include "core/shape.hpp"
#include "tests/physics/impact_helpers.hpp"

namespace {

using namespace talus;
using talus::test::make_material;

constexpr double kR = 1e-3;  // m

std::vector<Array3> forces_of(const Simulation& sim) {
  auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.step_engine().state().force);
  std::vector<Array3> out;
  for (std::size_t i = 0; i < f.extent(0); ++i) out.push_back({f(i).x, f(i).y, f(i).z});
  return out;
}

// Sum of |periods removed| over every grain and axis: how often grains
// crossed the boundary (the engine's own count, carried in checkpoints).
double crossings(const Simulation& sim) {
  const EngineState st = sim.step_engine().export_state();
  double n = 0;
  for (double v : st.real_block("grain.periodic_image")) n += std::fabs(v);
  return n;
}

double crossings_or_zero(const Simulation& sim, bool periodic) { return periodic ? crossings(sim) : 0.0; }

SceneDescription box_scene(const std::array<bool, 3>& periodic, const Array3& lo, const Array3& hi,
                           const Array3& gravity = {0, 0, 0}) {
  SceneDescription s;
  s.gravity = gravity;
  s.domain_lo = lo;
  s.domain_hi = hi;
  s.periodic = periodic;
  s.materials.push_back(make_material(1e5, 5e4, 0.5, 0.3));
  return s;
}

// Grain i near hi, grain j near lo: j's image beyond hi overlaps i by 0.1 r.
// At rest the primed force is Hooke's, K * overlap along +x on j, with K the
// two grains' stiffnesses in series (docs/contact_model.md): Kn / 2.
TEST(Periodic, SpheresTouchingAcrossTheBoundaryFeelHookesForce) {
  const double half = 0.01;
  SceneDescription s = box_scene({true, false, false}, {-half, -half, -half}, {half, half, half});
  add_sphere(s, {half - 0.95 * kR, 0, 0}, kR, test::kDensity);
  add_sphere(s, {-half + 0.95 * kR, 0, 0}, kR, test::kDensity);
  Simulation sim(s);
  const auto f = forces_of(sim);
  const double expected = 0.5 * 1e5 * (2 * kR - 1.9 * kR);
  EXPECT_NEAR(f[1][0], expected, 1e-9 * expected);
  EXPECT_NEAR(f[0][0], -expected, 1e-9 * expected);
  EXPECT_EQ(f[1][1], 0.0);
  EXPECT_EQ(f[1][2], 0.0);
  EXPECT_EQ(sim.candidate_pairs(), 1);
}

// The same colliding pair (friction, damping, spins, oblique) across the
// boundary of a periodic box and translated into a closed box: forces and
// motions agree to round-off at every step, while grain 0 wraps through hi
// in the middle of the contact (its image shift changes, the pair and its
// tangential history go on). Both drift along +x, the contact normal mostly
// along y.
TEST(Periodic, APairAcrossTheBoundaryCollidesLikeThePairInsideTheBox) {
  const double half = 0.01, period = 2 * half;
  const Array3 lo{-half, -half, -half}, hi{half, half, half};
  const Array3 xi_across{half - 1e-6, 0, 0}, xj_across{-half + 1e-6, 1.9 * kR, -0.2 * kR};
  const Array3 vi{0.06, 0.01, 0}, vj{0.04, -0.03, 0.02}, wi{0, 0, 30}, wj{10, 0, -20};
  SceneDescription across = box_scene({true, false, false}, lo, hi);
  add_sphere(across, xi_across, kR, test::kDensity, 0, vi, wi);
  add_sphere(across, xj_across, kR, test::kDensity, 0, vj, wj);
  // Inside: the pair translated by -half along x (j's image seen from i).
  SceneDescription inside = box_scene({false, false, false}, lo, hi);
  add_sphere(inside, {xi_across[0] - half, xi_across[1], xi_across[2]}, kR, test::kDensity, 0, vi, wi);
  add_sphere(inside, {xj_across[0] + period - half, xj_across[1], xj_across[2]}, kR, test::kDensity, 0, vj, wj);

  Simulation a(across), b(inside);
  ASSERT_EQ(a.time_step(), b.time_step());
  double largest = 0, worst_force = 0, worst_position = 0;
  bool wrapped = false;
  long touching_steps = 0;
  for (int n = 0; n < 200; ++n) {
    const auto fa = forces_of(a), fb = forces_of(b);
    const auto ga = a.grains(), gb = b.grains();
    if (fa[1][0] != 0) ++touching_steps;
    for (int g = 0; g < 2; ++g)
      for (int c = 0; c < 3; ++c) {
        largest = std::max(largest, std::fabs(fb[g][c]));
        worst_force = std::max(worst_force, std::fabs(fa[g][c] - fb[g][c]));
        // Positions: across = inside + half (grain 0) or + half - period (grain 1), modulo the period once 0 wraps.
        double d = ga[g].position[c] - gb[g].position[c];
        if (c == 0) {
          d -= half;
          if (d < -half) d += period;
          if (d > half) d -= period;
        }
        worst_position = std::max(worst_position, std::fabs(d));
      }
    if (ga[0].position[0] < 0) wrapped = true;  // grain 0 came back through lo
    a.run_steps(1);
    b.run_steps(1);
  }
  EXPECT_TRUE(wrapped) << "grain 0 never crossed the boundary";
  EXPECT_GT(touching_steps, 20);
  EXPECT_GT(largest, 1.0);  // N: they did collide
  EXPECT_LT(worst_force, 1e-8 * largest);
  EXPECT_LT(worst_position, 1e-12);
}

std::vector<Array3> torques_of(const Simulation& sim) {
  auto t = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.step_engine().state().torque);
  std::vector<Array3> out;
  for (std::size_t i = 0; i < t.extent(0); ++i) out.push_back({t(i).x, t(i).y, t(i).z});
  return out;
}

// Two rotated boxes (friction, damping, spins) touching across the boundary
// and the same pair translated into a closed box: forces and torques (the
// listing, exact evaluation, contact point and arms at the image) agree to
// round-off at every step, while grain 0 wraps through hi mid-contact.
TEST(Periodic, PolyhedraAcrossTheBoundaryCollideLikeThePairInsideTheBox) {
  const double half = 0.01, period = 2 * half;
  const Array3 lo{-half, -half, -half}, hi{half, half, half};
  const core::Shape shape = core::make_box_shape(1.6e-3, 1.6e-3, 1.2e-3, 2e-4);
  const std::array<double, 4> qi{0.9, 0.3, 0.2, 0.1}, qj{0.8, -0.1, 0.4, 0.3};
  auto unit = [](std::array<double, 4> q) {
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    for (double& c : q) c /= n;
    return q;
  };
  const Array3 xi{half - 2e-6, 0, 0}, xj{-half + 2e-6, 1.7e-3, 0.2e-3};  // j's image beside i, across hi
  const Array3 vi{0.06, 0.02, 0}, vj{0.04, -0.03, 0.01}, wi{0, 0, 20}, wj{10, 0, -15};
  auto scene = [&](bool periodic, double shift_i, double shift_j) {
    SceneDescription s = box_scene({periodic, false, false}, lo, hi);
    const int a = add_grain(s, shape, test::kDensity, 0, {xi[0] + shift_i, xi[1], xi[2]}, unit(qi));
    const int b = add_grain(s, shape, test::kDensity, 0, {xj[0] + shift_j, xj[1], xj[2]}, unit(qj));
    s.grains[a].velocity = vi;
    s.grains[a].angular_velocity = wi;
    s.grains[b].velocity = vj;
    s.grains[b].angular_velocity = wj;
    return s;
  };
  Simulation across(scene(true, 0, 0)), inside(scene(false, -half, period - half));
  ASSERT_EQ(across.time_step(), inside.time_step());
  double largest = 0, worst_force = 0, worst_torque = 0, largest_torque = 0;
  bool wrapped = false;
  long touching_steps = 0;
  for (int n = 0; n < 300; ++n) {
    const auto fa = forces_of(across), fb = forces_of(inside), ta = torques_of(across), tb = torques_of(inside);
    if (fb[1][0] != 0 || fb[1][1] != 0 || fb[1][2] != 0) ++touching_steps;
    for (int g = 0; g < 2; ++g)
      for (int c = 0; c < 3; ++c) {
        largest = std::max(largest, std::fabs(fb[g][c]));
        largest_torque = std::max(largest_torque, std::fabs(tb[g][c]));
        worst_force = std::max(worst_force, std::fabs(fa[g][c] - fb[g][c]));
        worst_torque = std::max(worst_torque, std::fabs(ta[g][c] - tb[g][c]));
      }
    if (across.grains()[0].position[0] < 0) wrapped = true;
    across.run_steps(1);
    inside.run_steps(1);
  }
  EXPECT_TRUE(wrapped) << "grain 0 never crossed the boundary";
  EXPECT_GT(touching_steps, 20);
  EXPECT_GT(largest, 0.1);  // N
  EXPECT_LT(worst_force, 1e-7 * largest);
  EXPECT_LT(worst_torque, 1e-7 * largest_torque);
}

struct SlabStats {
  double momentum_drift = 0;  // largest |P(t) - P(0)| along the periodic axes
  double momentum_scale = 0;  // sum of m |v| at the start
  double crossings = 0;
  int cross_boundary_contacts = 0;  // touching pairs seen farther apart than half a period
  bool inside = true;               // every sampled position in [lo, hi] along the periodic axes
};

// Steps a slab periodic in x and y between frictionless planes at z = lo, hi
// (gravity along -z only): the x and y momenta change only by round-off.
SlabStats run_slab(const SceneDescription& s, long steps, long every) {
  Simulation sim(s);
  auto momentum = [&](double* scale) {
    std::array<double, 2> p{0, 0};
    for (const GrainDescription& g : sim.grains()) {
      p[0] += g.mass * g.velocity[0];
      p[1] += g.mass * g.velocity[1];
      if (scale) *scale += g.mass * std::sqrt(g.velocity[0] * g.velocity[0] + g.velocity[1] * g.velocity[1]);
    }
    return p;
  };
  SlabStats r;
  const auto p0 = momentum(&r.momentum_scale);
  const double lx = s.domain_hi[0] - s.domain_lo[0], ly = s.domain_hi[1] - s.domain_lo[1];
  for (long n = 0; n < steps; n += every) {
    sim.run_steps(every);
    const auto p = momentum(nullptr);
    r.momentum_drift = std::max({r.momentum_drift, std::fabs(p[0] - p0[0]), std::fabs(p[1] - p0[1])});
    const auto grains = sim.grains();
    for (const GrainDescription& g : grains)
      for (int a = 0; a < 2; ++a)
        if (g.position[a] < s.domain_lo[a] || g.position[a] > s.domain_hi[a]) {
          if (r.inside) {
            const EngineState st = sim.step_engine().export_state();
            const auto& im = st.real_block("grain.periodic_image");
            const std::size_t gi = static_cast<std::size_t>(&g - grains.data());
            ADD_FAILURE() << "axis " << a << ": " << g.position[a] << " at step " << sim.step_count() << " grain " << gi
                          << " image " << im[3 * gi] << " " << im[3 * gi + 1] << " v " << g.velocity[a];
          }
          r.inside = false;
        }
    for (const PairForceRecord& c : sim.step_engine().touching_pair_forces()) {
      const Array3 &pi = grains[c.i].position, &pj = grains[c.j].position;
      if (std::fabs(pi[0] - pj[0]) > 0.5 * lx || std::fabs(pi[1] - pj[1]) > 0.5 * ly) ++r.cross_boundary_contacts;
    }
  }
  r.crossings = crossings(sim);
  return r;
}

SceneDescription slab_scene(double side, double height) {
  SceneDescription s = box_scene({true, true, false}, {0, 0, 0}, {side, side, height}, {0, 0, -9.81});
  s.materials[0] = make_material(1e3, 5e2, 0.6, 0.3);
  Material wall_material = make_material(1e3, 5e2, 0.6, 0.0);  // frictionless: no x, y force
  for (double z : {0.0, height}) {
    WallDescription w;
    w.point = {0, 0, z};
    w.normal = {0, 0, z == 0 ? 1.0 : -1.0};
    w.material = wall_material;
    s.walls.push_back(w);
  }
  return s;
}

TEST(Periodic, ASphereSlabConservesMomentumWhileGrainsCrossTheBoundary) {
  const double side = 0.012, height = 0.006, spacing = 2.4e-3;
  SceneDescription s = slab_scene(side, height);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> speed(-1.0, 1.0), jitter(-1e-4, 1e-4);
  for (int ix = 0; ix < 5; ++ix)
    for (int iy = 0; iy < 5; ++iy)
      for (int iz = 0; iz < 2; ++iz)
        add_sphere(s, {(ix + 0.5) * spacing + jitter(rng), (iy + 0.5) * spacing + jitter(rng), (iz + 0.6) * spacing},
                   kR, test::kDensity, 0, {speed(rng), speed(rng), speed(rng)},
                   {100 * speed(rng), 100 * speed(rng), 100 * speed(rng)});
  const SlabStats r = run_slab(s, 4000, 100);
  EXPECT_GT(r.crossings, 10) << "too few grains crossed the boundary";
  EXPECT_GT(r.cross_boundary_contacts, 0) << "no contact across the boundary was seen";
  EXPECT_TRUE(r.inside) << "a stored position lies outside the periodic box";
  EXPECT_LT(r.momentum_drift, 1e-12 * r.momentum_scale) << r.momentum_drift << " of " << r.momentum_scale;
}

TEST(Periodic, APolyhedralSlabConservesMomentumWhileGrainsCrossTheBoundary) {
  const double side = 0.012, height = 0.008, spacing = 4e-3;
  SceneDescription s = slab_scene(side, height);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> speed(-0.5, 0.5), unit(-1.0, 1.0);
  for (int ix = 0; ix < 3; ++ix)
    for (int iy = 0; iy < 3; ++iy)
      for (int iz = 0; iz < 2; ++iz) {
        double q[4] = {unit(rng), unit(rng), unit(rng), unit(rng)};
        const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        const int g = add_grain(s, core::make_box_shape(1.6e-3, 1.6e-3, 1.2e-3, 2e-4), test::kDensity, 0,
                                {(ix + 0.5) * spacing, (iy + 0.5) * spacing, (iz + 0.5) * spacing},
                                {q[0] / n, q[1] / n, q[2] / n, q[3] / n});
        s.grains[g].velocity = {speed(rng), speed(rng), speed(rng)};
        s.grains[g].angular_velocity = {50 * speed(rng), 50 * speed(rng), 50 * speed(rng)};
      }
  const SlabStats r = run_slab(s, 8000, 100);
  EXPECT_GT(r.crossings, 5) << "too few grains crossed the boundary";
  EXPECT_GT(r.cross_boundary_contacts, 0) << "no contact across the boundary was seen";
  EXPECT_TRUE(r.inside) << "a stored position lies outside the periodic box";
  EXPECT_LT(r.momentum_drift, 1e-12 * r.momentum_scale) << r.momentum_drift << " of " << r.momentum_scale;
}

// A lone sphere falling along a periodic axis wraps again and again; the
// reported potential is that of its unwrapped position, so kinetic plus
// potential energy stays what it was (velocity Verlet is exact for a
// constant force up to round-off), and the velocity is g t.
TEST(Periodic, AGrainFallingAlongAPeriodicAxisKeepsItsEnergy) {
  const double g = 20.0;
  SceneDescription s = box_scene({true, false, false}, {0, -0.01, -0.01}, {0.01, 0.01, 0.01}, {g, 0, 0});
  s.materials[0] = make_material(10, 5, 0.5, 0.3);  // soft: a time step of about 50 us
  add_sphere(s, {0.005, 0, 0}, kR, test::kDensity);
  Simulation sim(s);
  const EnergyReport e0 = sim.energy();
  const double duration = 0.1;  // falls 0.1 m: ten periods
  sim.run_for(duration);
  const EnergyReport e1 = sim.energy();
  const GrainDescription grain = sim.grains()[0];
  EXPECT_GE(crossings(sim), 9);
  EXPECT_GE(grain.position[0], 0.0);
  EXPECT_LE(grain.position[0], 0.01);
  EXPECT_NEAR(grain.velocity[0], g * sim.time(), 1e-9 * g * sim.time());
  const double total0 = e0.kinetic() + e0.gravitational_potential, total1 = e1.kinetic() + e1.gravitational_potential;
  EXPECT_NEAR(total1, total0, 1e-9 * e1.kinetic());
  EXPECT_GT(e1.kinetic(), 0.5 * grain.mass * g * 0.09);
}

// A box drifting along a periodic axis, wrapping again and again, is
// relisted as often as the same box drifting through a closed box as wide
// as its path: a wrap is no motion for the polyhedral motion bound.
TEST(Periodic, AWrapAloneCallsForNoRelisting) {
  auto drift = [](const std::array<bool, 3>& periodic, double length) {
    SceneDescription s = box_scene(periodic, {0, -0.01, -0.01}, {length, 0.01, 0.01});
    s.materials[0] = make_material(10, 5, 0.5, 0.3);  // soft: a few hundred steps
    const int g = add_grain(s, core::make_box_shape(1.6e-3, 1.6e-3, 1.2e-3, 2e-4), test::kDensity, 0,
                            {0.006, 0, 0});
    s.grains[g].velocity = {1.0, 0, 0};
    Simulation sim(s);
    sim.run_for(0.05);  // 5 cm: four periods of 12 mm
    return std::make_pair(sim.step_engine().contact_work().feature_listings, crossings_or_zero(sim, periodic[0]));
  };
  const auto periodic = drift({true, false, false}, 0.012), closed = drift({false, false, false}, 0.1);
  std::printf("drift: periodic %ld feature listings over %.0f wraps, closed %ld\n", periodic.first, periodic.second,
              closed.first);
  EXPECT_GE(periodic.second, 3.0);
  EXPECT_GT(closed.first, 2);  // the drift alone relists
  EXPECT_LE(periodic.first, closed.first + 1) << "relisted at wraps";
}

// A period shorter than 3 cells (a grain could meet its own image) and a
// wall that would not repeat are refused, naming the key and the fix.
TEST(Periodic, BadPeriodicScenesAreRefused) {
  SceneDescription s = box_scene({true, false, false}, {0, -0.01, -0.01}, {0.005, 0.01, 0.01});
  add_sphere(s, {0.0025, 0, 0}, kR, test::kDensity);
  try {
    Simulation sim(s);
    ADD_FAILURE() << "a 5 mm period of 2 mm spheres was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("domain.periodic: the period along x"), std::string::npos) << e.what();
  }
  SceneDescription w = box_scene({false, false, true}, {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  add_sphere(w, {0, 0, 0.002}, kR, test::kDensity);
  w.walls.push_back(WallDescription{});  // a base plane, normal +z
  w.walls.back().material = w.materials[0];
  try {
    Simulation sim(w);
    ADD_FAILURE() << "a plane across the periodic z axis was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("periodic z axis"), std::string::npos) << e.what();
  }
  // A base turning about y would tilt its normal towards the periodic x axis.
  SceneDescription turning = box_scene({true, false, false}, {-0.01, -0.01, -0.01}, {0.01, 0.01, 0.01});
  add_sphere(turning, {0, 0, 0.002}, kR, test::kDensity);
  turning.walls.push_back(WallDescription{});
  turning.walls.back().material = turning.materials[0];
  turning.walls.back().angular_velocity = {0, 1, 0};
  try {
    Simulation sim(turning);
    ADD_FAILURE() << "a plane turning towards the periodic x axis was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("its rotation turns its normal towards the periodic x axis"),
              std::string::npos)
        << e.what();
  }
}

// A slice of a long drum: an infinite cylinder along the periodic axis x,
// turning about its axis, is accepted, and friction drags a sphere resting
// on its bottom the way the drum's surface moves there: omega x r =
// (-2, 0, 0) x (0, 0, -R) points to -y; nothing pushes it along x.
TEST(Periodic, ADrumAlongThePeriodicAxisMayTurnAboutIt) {
  SceneDescription s = box_scene({true, false, false}, {-0.01, -0.02, -0.02}, {0.01, 0.02, 0.02}, {0, 0, -9.81});
  s.materials[0] = make_material(10, 5, 0.5, 0.3);  // soft: a time step of about 50 us
  WallDescription drum;
  drum.kind = WallKind::Cylinder;
  drum.point = {0, 0, 0};
  drum.normal = {1, 0, 0};
  drum.radius = 0.015;
  drum.material = s.materials[0];
  drum.angular_velocity = {-2, 0, 0};
  drum.motion_stop = 1.0;
  s.walls.push_back(drum);
  add_sphere(s, {0, 0, -0.015 + kR}, kR, test::kDensity);
  Simulation sim(s);
  sim.run_for(0.05);
  const GrainDescription g = sim.grains()[0];
  EXPECT_LT(g.velocity[1], -1e-3);  // m/s: dragged by the turning drum
  EXPECT_NEAR(g.velocity[0], 0.0, 1e-12);
}

}  // namespace
