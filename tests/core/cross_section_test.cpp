// Cross-section geometry against the paper's quoted radii and angles.
#include <kernels/constants.hpp>
#include "core/cross_section.hpp"

#include <gtest/gtest.h>

#include <cmath>

using talus::core::CrossSection;

namespace {
using talus::kPi;
constexpr double kDeg = kPi / 180.0;

void expect_angles(const std::vector<double>& got, const std::vector<double>& degrees) {
  ASSERT_EQ(got.size(), degrees.size());
  for (std::size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i] / kDeg, degrees[i], 1e-9);
}
}  // namespace

TEST(CrossSection, SquareRadiiAndDirections) {
  const CrossSection s = CrossSection::square(0.05);
  EXPECT_NEAR(s.area(), 0.0025, 1e-18);
  EXPECT_NEAR(s.centroid().norm(), 0.0, 1e-18);
  EXPECT_NEAR(s.equivalent_radius(), std::sqrt(0.0025 / kPi), 1e-15);
  expect_angles(s.edge_directions(), {0, 90, 180, 270});
  expect_angles(s.vertex_directions(), {45, 135, 225, 315});
  for (double t : s.edge_directions()) EXPECT_NEAR(s.radius_along(t), 0.025, 1e-15);       // R_i^e = 2.5 cm
  for (double t : s.vertex_directions()) EXPECT_NEAR(s.radius_along(t), 0.025 * std::sqrt(2.0), 1e-15);
  // Any direction: the ray ends on an edge line x = 2.5 cm.
  EXPECT_NEAR(s.radius_along(20 * kDeg), 0.025 / std::cos(20 * kDeg), 1e-15);
}

TEST(CrossSection, TriangleVertexAtTop) {
  const CrossSection t = CrossSection::triangle(0.06);
  EXPECT_NEAR(t.area(), std::sqrt(3.0) / 4 * 0.0036, 1e-17);
  EXPECT_NEAR(t.centroid().norm(), 0.0, 1e-17);
  expect_angles(t.vertex_directions(), {90, 210, 330});
  expect_angles(t.edge_directions(), {30, 150, 270});
  const double re = t.radius_along(270 * kDeg), rv = t.radius_along(90 * kDeg);
  EXPECT_NEAR(re, 0.06 / (2 * std::sqrt(3.0)), 1e-15);
  EXPECT_NEAR(rv / re, 2.0, 1e-12);  // the paper's ratio 2.0
}

TEST(CrossSection, RectanglesLongShortEdgeAndVertex) {
  const CrossSection r63 = CrossSection::rectangle(0.06, 0.03);
  expect_angles(r63.long_edge_directions(), {0, 180});
  expect_angles(r63.short_edge_directions(), {90, 270});
  EXPECT_NEAR(r63.radius_along(0.0), 0.03, 1e-15);      // R_i^el = 3 cm
  EXPECT_NEAR(r63.radius_along(kPi / 2), 0.015, 1e-15);  // R_i^es = 1.5 cm
  const auto v63 = r63.vertex_directions();
  EXPECT_NEAR(v63[0] / kDeg, 26.565, 1e-3);  // paper: 26.6 degrees
  EXPECT_NEAR(r63.radius_along(v63[0]), 0.0335, 1e-4);  // paper: ~3.35 cm
  const CrossSection r82 = CrossSection::rectangle(0.08, 0.02);
  EXPECT_NEAR(r82.vertex_directions()[0] / kDeg, 14.036, 1e-3);  // paper: 14 degrees
  EXPECT_NEAR(r82.radius_along(r82.vertex_directions()[0]), 0.0412, 1e-4);
  EXPECT_NEAR(r82.equivalent_radius(), std::sqrt(0.0016 / kPi), 1e-15);
  EXPECT_THROW(CrossSection::square(0.05).long_edge_directions(), std::logic_error);
}

TEST(CrossSection, CircleAndPolygon) {
  const double R = 0.025;
  const int n = talus::core::circle_segments(R, 0.002);
  EXPECT_LE(R * (1 - std::cos(kPi / n)), 0.01 * 0.002);
  const CrossSection c = CrossSection::circle(R, n);
  EXPECT_NEAR(c.area(), 0.5 * n * R * R * std::sin(2 * kPi / n), 1e-15);
  EXPECT_NEAR(c.equivalent_radius(), R, 0.001 * R);
  for (double t = 0; t < 2 * kPi; t += 0.1) EXPECT_NEAR(c.radius_along(t), R, 0.01 * 0.002);
  EXPECT_TRUE(c.edge_directions().empty());
  // Any convex polygon; centroid and R along a direction from it.
  const CrossSection p = CrossSection::polygon({{0, 0}, {4, 0}, {4, 2}, {0, 2}});
  EXPECT_NEAR((p.centroid() - Eigen::Vector2d(2, 1)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(p.radius_along(kPi), 2.0, 1e-15);
  EXPECT_TRUE(p.contains({1, 1}));
  EXPECT_FALSE(p.contains({5, 1}));
}

TEST(CrossSection, BadPolygonsThrow) {
  EXPECT_THROW(CrossSection::polygon({{0, 0}, {0, 1}, {1, 1}, {1, 0}}), std::invalid_argument);  // clockwise
  EXPECT_THROW(CrossSection::polygon({{0, 0}, {2, 0}, {1, 0.2}, {2, 2}, {0, 2}}), std::invalid_argument);  // concave
  EXPECT_THROW(CrossSection::polygon({{0, 0}, {1, 0}}), std::invalid_argument);
  EXPECT_THROW(CrossSection::square(-1.0), std::invalid_argument);
  EXPECT_THROW(CrossSection::circle(1.0, 2), std::invalid_argument);
}
