// Same scene, same backend and thread count: bitwise identical trajectories
// (no floating-point atomics; pair and gather orders fixed).
#include <gtest/gtest.h>

#include <cstring>

#include "core/sphere_bed.hpp"
#include "tests/physics/impact_helpers.hpp"

namespace talus::test {
namespace {

std::vector<GrainDescription> pour(long steps, long* rebuilds) {
  SphereBedSpec spec;
  spec.grain_count = 2000;
  spec.grains_across = 12;
  spec.spacing = 1.05;
  spec.jitter = 0.02;
  spec.grain_material = make_material(1e3, 2.0 / 7.0 * 1e3, 0.3, 0.4);
  spec.wall_material = spec.grain_material;
  Simulation sim(make_poured_sphere_bed(spec));
  sim.run_steps(steps);
  *rebuilds = sim.pair_list_rebuilds();
  return sim.grains();
}

TEST(Determinism, TwoRunsAreBitwiseIdentical) {
  long rebuilds_a = 0, rebuilds_b = 0;
  const auto a = pour(4000, &rebuilds_a);
  const auto b = pour(4000, &rebuilds_b);
  std::printf("determinism: %zu grains, 4000 steps, %ld pair list rebuilds\n", a.size(), rebuilds_a);
  EXPECT_GT(rebuilds_a, 2);  // the run crosses rebuilds, with history carried
  EXPECT_EQ(rebuilds_a, rebuilds_b);
  ASSERT_EQ(a.size(), b.size());
  int differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool same = std::memcmp(a[i].position.data(), b[i].position.data(), sizeof(Array3)) == 0 &&
                      std::memcmp(a[i].velocity.data(), b[i].velocity.data(), sizeof(Array3)) == 0 &&
                      std::memcmp(a[i].angular_velocity.data(), b[i].angular_velocity.data(), sizeof(Array3)) == 0 &&
                      std::memcmp(a[i].orientation.data(), b[i].orientation.data(), 4 * sizeof(double)) == 0;
    if (!same) ++differing;
  }
  EXPECT_EQ(differing, 0);
  // The run did something: grains moved and spun.
  double spin = 0;
  for (const auto& g : a) spin = std::max(spin, std::fabs(g.angular_velocity[0]) + std::fabs(g.angular_velocity[1]));
  EXPECT_GT(spin, 0);
}

}  // namespace
}  // namespace talus::test
