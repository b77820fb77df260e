// Far from the origin (tests/stability/README.md): the reduced column moved
// rigidly by 1 km along x, y and z collapses as it does at the origin. In
// double precision a position of 1 km carries 1.1e-13 m of round-off, 6e-11
// of the cell size, so every overlap and force starts equal to about 1e-8 of
// itself; the collapse is chaotic and amplifies that, so the criterion is on
// what the study measures, not on bits: after 2000 steps (28 ms, the column
// spreading) the run-out (the farthest grain centre from the column's axis)
// and the mean height of the grains agree within 2 % of the cell size, and
// no grain has gone below the base in either run. talus computes in double
// precision only (there is no mixed-precision path to bound).
#include "tests/polyhedra/voronoi_column.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

namespace talus::test {
namespace {

double initial_run_out() {
  const Column c = make_column(11, 0.012);
  double r = 0;
  for (const auto& g : c.scene.grains) r = std::max(r, std::hypot(g.position[0], g.position[1]));
  return r;
}

struct Spread {
  double run_out = 0;      // farthest grain centre from the axis, horizontal
  double mean_height = 0;  // above the base
  double lowest = 0;       // lowest centre above the base
};

Spread collapse(const Eigen::Vector3d& offset, long steps) {
  const Column c = make_column(11, 0.012, offset);
  auto engine = make_step_engine(c.scene, c.settings).engine;
  engine->advance(steps);
  const HostState h = host_state(*engine);
  Spread s;
  s.lowest = INFINITY;
  for (const auto& x : h.position) {
    const Eigen::Vector3d local = x - offset;
    s.run_out = std::max(s.run_out, std::hypot(local.x(), local.y()));
    s.mean_height += local.z();
    s.lowest = std::min(s.lowest, local.z());
  }
  s.mean_height /= static_cast<double>(h.position.size());
  return s;
}

TEST(FarFromOrigin, AColumnOneKilometreAwayCollapsesAlike) {
  const long steps = 2000;
  const Spread here = collapse({0, 0, 0}, steps), far = collapse({1000, 1000, 1000}, steps);
  std::printf("run-out %.6e m here, %.6e m at 1 km (difference %.2e d); mean height %.6e / %.6e m (%.2e d); "
              "lowest centre %.3e / %.3e m\n",
              here.run_out, far.run_out, std::fabs(here.run_out - far.run_out) / kColumnCell, here.mean_height,
              far.mean_height, std::fabs(here.mean_height - far.mean_height) / kColumnCell, here.lowest, far.lowest);
  const double start = initial_run_out();
  std::printf("run-out at release %.6e m\n", start);
  EXPECT_GT(here.run_out, start + 0.2 * kColumnCell) << "the column did not spread: the comparison would say nothing";
  EXPECT_LT(std::fabs(here.run_out - far.run_out), 0.02 * kColumnCell);
  EXPECT_LT(std::fabs(here.mean_height - far.mean_height), 0.02 * kColumnCell);
  EXPECT_GT(here.lowest, 0.0);
  EXPECT_GT(far.lowest, 0.0);
}

}  // namespace
}  // namespace talus::test
