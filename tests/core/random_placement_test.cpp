// Random placement: rotations uniform on SO(3) have the Haar measure's
// moments; placed spheres lie inside their region and apart; a region that
// cannot take another sphere says so.
#include "core/random_placement.hpp"

#include <gtest/gtest.h>

#include <cmath>

using talus::core::FillRegion;
using talus::core::SpherePlacement;

// Under the Haar measure every entry of the rotation matrix has mean 0 and
// mean square 1/3 (each column is a uniform unit vector). With N draws the
// sample means have standard errors sqrt(1/3 / N) and, for the squares,
// sqrt((1/5 - 1/9) / N); 20 000 draws, 5 standard errors.
TEST(RandomPlacement, RotationsHaveTheHaarMoments) {
  std::mt19937_64 rng(42);
  const int n = 20000;
  Eigen::Matrix3d mean = Eigen::Matrix3d::Zero(), mean_square = Eigen::Matrix3d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Quaterniond q = talus::core::uniform_rotation(rng);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_GE(q.w(), 0.0);
    const Eigen::Matrix3d r = q.toRotationMatrix();
    mean += r / n;
    mean_square += r.cwiseProduct(r) / n;
  }
  const double mean_error = std::sqrt(1.0 / 3.0 / n), square_error = std::sqrt((1.0 / 5.0 - 1.0 / 9.0) / n);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(mean(i, j), 0.0, 5 * mean_error) << i << j;
      EXPECT_NEAR(mean_square(i, j), 1.0 / 3.0, 5 * square_error) << i << j;
    }
}

TEST(RandomPlacement, SpheresLieInsideAndApart) {
  for (const FillRegion& region : {FillRegion::box({0, 0, 0}, {1, 2, 3}), FillRegion::cylinder({1, -1}, 0.8, 0.5, 2.5)}) {
    SpherePlacement placement(region, 0.12);
    std::mt19937_64 rng(3);
    std::vector<std::pair<Eigen::Vector3d, double>> placed;
    for (int k = 0; k < 200; ++k) {
      const double r = 0.05 + 0.07 * talus::core::uniform01(rng);
      const auto c = placement.place(r, rng, 1000);
      ASSERT_TRUE(c) << k;
      EXPECT_TRUE(region.holds(*c, r));
      placed.emplace_back(*c, r);
    }
    EXPECT_EQ(placement.count(), 200u);
    for (std::size_t i = 0; i < placed.size(); ++i)
      for (std::size_t j = i + 1; j < placed.size(); ++j)
        EXPECT_GE((placed[i].first - placed[j].first).norm(), placed[i].second + placed[j].second);
  }
}

// A sphere wider than the region never fits; a full region refuses after its tries.
TEST(RandomPlacement, NoPlaceIsSaid) {
  std::mt19937_64 rng(1);
  SpherePlacement wide(FillRegion::box({0, 0, 0}, {1, 1, 1}), 0.6);
  EXPECT_FALSE(wide.place(0.6, rng, 1000));
  // One sphere of radius 0.5 fills the unit cube's only place.
  SpherePlacement full(FillRegion::box({0, 0, 0}, {1, 1, 1}), 0.5);
  ASSERT_TRUE(full.place(0.5, rng, 10));
  EXPECT_FALSE(full.place(0.5, rng, 1000));
  EXPECT_EQ(full.count(), 1u);
  EXPECT_NEAR(FillRegion::cylinder({0, 0}, 2, 1, 4).volume(), 12 * 3.14159265358979323846, 1e-12);
  EXPECT_DOUBLE_EQ(FillRegion::box({0, 0, 0}, {1, 2, 3}).volume(), 6.0);
}

// Obstacles (another generator's grains), larger than the placed spheres or
// not, are kept clear of; one that cannot reach the region is dropped.
TEST(RandomPlacement, ObstaclesAreKeptClearOf) {
  const FillRegion region = FillRegion::box({0, 0, 0}, {1, 1, 1});
  SpherePlacement placement(region, 0.05);
  const std::vector<std::pair<Eigen::Vector3d, double>> obstacles = {
      {{0.5, 0.5, 0.5}, 0.3}, {{0.1, 0.1, 0.1}, 0.04}, {{1.02, 0.5, 0.5}, 0.1}};
  for (const auto& [c, r] : obstacles) placement.add_obstacle(c, r);
  placement.add_obstacle({5, 5, 5}, 0.04);  // far outside
  EXPECT_EQ(placement.count(), 3u);
  std::mt19937_64 rng(9);
  for (int k = 0; k < 300; ++k) {
    const auto c = placement.place(0.05, rng, 1000);
    ASSERT_TRUE(c) << k;
    for (const auto& [o, r] : obstacles) EXPECT_GE((*c - o).norm(), 0.05 + r) << k;
  }
}
