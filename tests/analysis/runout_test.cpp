// Run-out analysis against deposits whose answer is known by construction.
#include <kernels/constants.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "app/analysis/runout.hpp"

namespace {

using talus::analysis::deposit_height_map;
using talus::analysis::deposit_membership;
using talus::analysis::DepositRule;
using talus::analysis::GrainPoint;
using talus::analysis::measure_direction;
using talus::analysis::polar_histogram;
using talus::analysis::runout_along;
using talus::analysis::runout_in_sector;
using talus::analysis::ScalingParameters;

using talus::kPi;

// One layer of touching grains (spacing 2 r) filling a square of half-side h
// centred at (cx, cy).
std::vector<GrainPoint> square_layer(double h, double r, double cx, double cy) {
  std::vector<GrainPoint> grains;
  const int n = static_cast<int>(std::round(h / r));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j) grains.push_back({cx + i * r, cy + j * r, r, r});
  return grains;
}

TEST(Runout, SquareDepositGivesEdgeAndVertexRadii) {
  const double h = 0.05, r = 0.001;  // half-side 5 cm, grains of 2 mm at 1 mm pitch (overlapping: linked)
  auto grains = square_layer(h, r, 0.3, -0.2);
  DepositRule rule;
  const auto member = deposit_membership(grains, rule);
  ASSERT_EQ(std::accumulate(member.begin(), member.end(), 0), static_cast<int>(grains.size()));
  // Edge direction: the ray along +x runs through the centre of the edge grain (h, 0).
  EXPECT_NEAR(runout_along(grains, member, 0.3, -0.2, 0.0), h + r, 1e-12);
  EXPECT_NEAR(runout_along(grains, member, 0.3, -0.2, kPi / 2), h + r, 1e-12);
  // Vertex direction: through the corner grain's centre (h, h).
  EXPECT_NEAR(runout_along(grains, member, 0.3, -0.2, kPi / 4), std::sqrt(2.0) * h + r, 1e-12);
  EXPECT_NEAR(runout_along(grains, member, 0.3, -0.2, -3 * kPi / 4), std::sqrt(2.0) * h + r, 1e-12);
}

TEST(Runout, IsolatedGrainsDoNotCount) {
  const double h = 0.02, r = 0.001;
  auto grains = square_layer(h, r, 0.0, 0.0);
  const std::size_t body = grains.size();
  const std::vector<unsigned char> all_body(body, 1);
  const double body_runout = runout_along(grains, all_body, 0.0, 0.0, 0.0);
  EXPECT_NEAR(body_runout, h + r, 1e-12);
  grains.push_back({0.1, 0.0, r, r});  // a ballistic grain far out along +x
  grains.push_back({0.1 + 1.5 * r, 0.0, r, r});  // and its partner: a pair is still not the deposit
  const auto member = deposit_membership(grains, DepositRule{});
  EXPECT_EQ(std::accumulate(member.begin(), member.end(), 0), static_cast<int>(body));
  EXPECT_EQ(member[body], 0);
  EXPECT_EQ(member[body + 1], 0);
  EXPECT_EQ(runout_along(grains, member, 0.0, 0.0, 0.0), body_runout);
}

TEST(Runout, RayMeetsTheDiscOffItsCentre) {
  // A grain of radius r whose centre lies 0.6 r off the ray: the ray leaves
  // its disc at along + sqrt(r^2 - (0.6 r)^2) = along + 0.8 r.
  const double r = 0.001;
  std::vector<GrainPoint> grains{{0.02, 0.0006, 0.0, r}};
  const std::vector<unsigned char> all(1, 1);
  EXPECT_NEAR(runout_along(grains, all, 0.0, 0.0, 0.0), 0.02 + 0.8 * r, 1e-15);
}

TEST(Runout, RayThatMeetsNoGrainHasNoRunout) {
  std::vector<GrainPoint> grains{{0.01, 0.0, 0.0, 0.001}, {0.011, 0.0, 0.0, 0.001}};
  const auto member = deposit_membership(grains, DepositRule{});
  EXPECT_TRUE(std::isnan(runout_along(grains, member, 0.0, 0.0, kPi / 2)));
  EXPECT_TRUE(std::isnan(runout_along(grains, member, 0.0, 0.0, kPi)));  // behind the axis
}

TEST(Runout, SectorRuleTakesTheQuantileOfTheOuterDistancesInTheSector) {
  // Twenty grains of radius r on the +x axis at 1..20 cm, in the deposit;
  // grains outside the +-5 degree sector (at 10 degrees, and behind the
  // axis) and a grain outside the deposit do not count.
  const double r = 0.001;
  std::vector<GrainPoint> grains;
  for (int k = 1; k <= 20; ++k) grains.push_back({0.01 * k, 0.0, 0.0, r});
  grains.push_back({0.5 * std::cos(10 * kPi / 180), 0.5 * std::sin(10 * kPi / 180), 0.0, r});
  grains.push_back({-0.5, 0.0, 0.0, r});
  grains.push_back({0.6, 0.0, 0.0, r});
  std::vector<unsigned char> member(grains.size(), 1);
  member.back() = 0;
  const double w = 5 * kPi / 180;
  // Nearest rank: ceil(0.95 * 20) = 19th smallest of 1..20 cm, plus r.
  EXPECT_NEAR(runout_in_sector(grains, member, 0.0, 0.0, 0.0, w, 0.95), 0.19 + r, 1e-12);
  EXPECT_NEAR(runout_in_sector(grains, member, 0.0, 0.0, 0.0, w, 1.0), 0.20 + r, 1e-12);
  EXPECT_NEAR(runout_in_sector(grains, member, 0.0, 0.0, 0.0, w, 0.01), 0.01 + r, 1e-12);
  // The sector wraps around 2 pi; the ray rule would see the grain at 10 degrees only with a wider sector.
  EXPECT_NEAR(runout_in_sector(grains, member, 0.0, 0.0, 2 * kPi - 1e-9, w, 1.0), 0.20 + r, 1e-12);
  EXPECT_NEAR(runout_in_sector(grains, member, 0.0, 0.0, 0.0, 11 * kPi / 180, 1.0), 0.5 + r, 1e-12);
  EXPECT_NEAR(runout_in_sector(grains, member, 0.0, 0.0, kPi, w, 1.0), 0.5 + r, 1e-12);
  // One grain that joins the front moves the 95 % quantile by one rank, the farthest point by the whole gap.
  member.back() = 1;
  EXPECT_NEAR(runout_in_sector(grains, member, 0.0, 0.0, 0.0, w, 0.95), 0.20 + r, 1e-12);
  EXPECT_NEAR(runout_in_sector(grains, member, 0.0, 0.0, 0.0, w, 1.0), 0.6 + r, 1e-12);
  EXPECT_TRUE(std::isnan(runout_in_sector(grains, member, 0.0, 0.0, kPi / 2, w, 0.95)));
  EXPECT_THROW(runout_in_sector(grains, member, 0.0, 0.0, 0.0, 0.0, 0.95), std::invalid_argument);
}

TEST(Runout, NonFiniteGrainIsAnError) {
  std::vector<GrainPoint> grains{{std::nan(""), 0.0, 0.0, 0.001}};
  EXPECT_THROW(deposit_membership(grains, DepositRule{}), std::invalid_argument);
}

TEST(PolarHistogramTest, UniformRingFillsEveryBinEqually) {
  // 1000 grains at the centres of 100 bins, 10 per bin: each bin holds 1 %.
  std::vector<GrainPoint> grains;
  for (int k = 0; k < 100; ++k)
    for (int m = 0; m < 10; ++m) {
      const double phi = (k + 0.05 + 0.09 * m) * 2 * kPi / 100;
      grains.push_back({1.0 + std::cos(phi), 2.0 + std::sin(phi), 0.0, 0.001});
    }
  const auto fraction = polar_histogram(grains, 1.0, 2.0, 100);
  ASSERT_EQ(fraction.size(), 100u);
  for (double f : fraction) EXPECT_NEAR(f, 0.01, 1e-15);
  EXPECT_NEAR(std::accumulate(fraction.begin(), fraction.end(), 0.0), 1.0, 1e-12);
}

TEST(PolarHistogramTest, BinsAreOpenBelowAndClosedAbove) {
  // A grain exactly at 3.6° belongs to (0°, 3.6°], bin 0; one at 0° to (356.4°, 360°], bin 99.
  const double w = 2 * kPi / 100;
  std::vector<GrainPoint> grains{{std::cos(w), std::sin(w), 0.0, 0.001}, {1.0, 0.0, 0.0, 0.001}};
  const auto fraction = polar_histogram(grains, 0.0, 0.0, 100);
  EXPECT_DOUBLE_EQ(fraction[0], 0.5);
  EXPECT_DOUBLE_EQ(fraction[99], 0.5);
}

TEST(HeightMapTest, HoldsTheHighestTopPerCell) {
  // A cone of grains: a grain at horizontal distance rho sits at z = 0.01 - rho.
  std::vector<GrainPoint> grains;
  for (int i = -10; i <= 10; ++i)
    for (int j = -10; j <= 10; ++j) {
      const double x = 0.001 * i + 0.0005, y = 0.001 * j + 0.0005;  // one grain per 1 mm cell, at its centre
      grains.push_back({x, y, 0.01 - std::hypot(x, y), 0.0005});
    }
  const std::vector<unsigned char> all(grains.size(), 1);
  const auto map = deposit_height_map(grains, all, 0.001);
  ASSERT_EQ(map.nx, 21);
  ASSERT_EQ(map.ny, 21);
  EXPECT_NEAR(map.x0, -0.010, 1e-15);
  for (const auto& g : grains) {
    const int i = static_cast<int>(std::floor((g.x - map.x0) / map.cell));
    const int j = static_cast<int>(std::floor((g.y - map.y0) / map.cell));
    EXPECT_DOUBLE_EQ(map.top[static_cast<std::size_t>(j) * map.nx + i], g.z + g.radius);
  }
  // A grain above another in the same cell: the higher top wins; cells without grains are NaN.
  grains.push_back({0.0005, 0.0005, 0.02, 0.0005});
  grains.push_back({0.0305, 0.0005, 0.0, 0.0005});
  const auto with_stack = deposit_height_map(grains, std::vector<unsigned char>(grains.size(), 1), 0.001);
  EXPECT_DOUBLE_EQ(with_stack.top[10 * with_stack.nx + 10], 0.0205);
  EXPECT_TRUE(std::isnan(with_stack.top[10 * with_stack.nx + 25]));
  EXPECT_THROW(deposit_height_map(grains, std::vector<unsigned char>(grains.size(), 1), 0.0), std::invalid_argument);
  EXPECT_THROW(deposit_height_map(grains, all, 0.001), std::invalid_argument);  // flags of the wrong length
}

TEST(MeasureDirectionTest, MatchesTheDefinitions) {
  ScalingParameters s;
  s.mu_w = 0.4;
  s.mu_p = 0.2;
  s.alpha_c_inf = 1.0;
  // Square of side 5 cm, edge direction: R_i = 2.5 cm; H = 10 cm; d = 2 mm.
  const double R_i = 0.025, R_equiv = std::sqrt(0.05 * 0.05 / kPi), H = 0.10, d = 0.002;
  const auto m = measure_direction(0.0, R_i, 0.07, H, R_equiv, d, s);
  EXPECT_DOUBLE_EQ(m.alpha, 4.0);
  EXPECT_NEAR(m.alpha_eff, 4.0 / std::sqrt(0.8), 1e-14);
  EXPECT_NEAR(m.Rn, (0.07 - 0.025) / 0.025, 1e-14);
  EXPECT_NEAR(m.Rt, (0.07 - 0.025) / R_equiv, 1e-14);
  EXPECT_NEAR(m.fss_y, m.Rt * std::pow(12.5, 0.28 / 1.39), 1e-12);
  ASSERT_TRUE(m.fss_x.has_value());
  EXPECT_NEAR(*m.fss_x, (m.alpha_eff - 1.0) * std::pow(12.5, 1.0 / 1.39), 1e-12);
  s.alpha_c_inf.reset();
  EXPECT_FALSE(measure_direction(0.0, R_i, 0.07, H, R_equiv, d, s).fss_x.has_value());
  EXPECT_THROW(measure_direction(0.0, 0.0, 0.07, H, R_equiv, d, s), std::invalid_argument);
}

}  // namespace
