// Erosion by r then dilation by r: outer size kept, too-small cells rejected.
#include <kernels/constants.hpp>
#include "core/erosion.hpp"

#include "core/mass_properties.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using talus::core::Shape;

namespace {

// Support function of the dilated solid: max over the grain of n . x.
double support(const Shape& s, const Eigen::Vector3d& n) {
  double best = -INFINITY;
  for (const auto& v : s.vertices) best = std::max(best, n.dot(v));
  return best + s.sphero_radius * n.norm();
}

}  // namespace

TEST(Erosion, BoxKeepsItsOuterSize) {
  const double a = 1.0, b = 0.6, c = 0.3, r = 0.1;
  const Shape cell = talus::core::make_box_shape(a, b, c, 0.0);
  const talus::core::ErosionResult e = talus::core::erode(cell, r);
  ASSERT_TRUE(e.shape) << e.reason;
  const Shape& g = *e.shape;
  EXPECT_DOUBLE_EQ(g.sphero_radius, r);
  EXPECT_EQ(g.faces.size(), 6u);
  EXPECT_EQ(g.vertices.size(), 8u);
  // Core is the (a-2r) x (b-2r) x (c-2r) box; the grain's extent is the cell's.
  for (const auto& v : g.vertices) {
    EXPECT_NEAR(std::abs(v.x()), 0.5 * a - r, 1e-14);
    EXPECT_NEAR(std::abs(v.y()), 0.5 * b - r, 1e-14);
    EXPECT_NEAR(std::abs(v.z()), 0.5 * c - r, 1e-14);
  }
  for (const auto& f : cell.faces) EXPECT_NEAR(support(g, f.normal), f.offset, 1e-14);
  // Volume: rounded box with core (a-2r)(b-2r)(c-2r).
  const double pi = talus::kPi;
  const double A = a - 2 * r, B = b - 2 * r, C = c - 2 * r;
  const double v = A * B * C + 2 * r * (A * B + B * C + C * A) + pi * r * r * (A + B + C) + 4.0 / 3.0 * pi * r * r * r;
  EXPECT_NEAR(talus::core::compute_mass_properties(g).volume, v, 1e-12 * v);
}

TEST(Erosion, ConvexCellFacesStayTangentToTheGrain) {
  // A random convex cell: every face that survives erosion is still touched
  // by the grain; no part of the grain leaves the cell.
  std::mt19937_64 rng(5);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 30; ++i) {
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k) p[k] = (rng() >> 11) * 0x1.0p-53 - 0.5;
    pts.push_back(p.normalized() * 0.001);
  }
  const Shape cell = talus::core::make_hull_shape(pts, 0.0);
  const double r = 0.0001;
  const auto e = talus::core::erode(cell, r);
  ASSERT_TRUE(e.shape) << e.reason;
  int tangent = 0;
  for (const auto& f : cell.faces) {
    const double h = support(*e.shape, f.normal);
    EXPECT_LE(h, f.offset + 1e-15);
    if (std::abs(h - f.offset) < 1e-15) ++tangent;
  }
  EXPECT_EQ(tangent, static_cast<int>(e.shape->faces.size()));
  EXPECT_GT(talus::core::compute_mass_properties(*e.shape).volume,
            0.8 * talus::core::compute_mass_properties(cell).volume);
}

TEST(Erosion, TooSmallCellIsRejectedWithAReason) {
  const Shape thin = talus::core::make_box_shape(1.0, 1.0, 0.15, 0.0);
  const auto e = talus::core::erode(thin, 0.1);
  EXPECT_FALSE(e.shape);
  EXPECT_FALSE(e.reason.empty());
  // Exactly the inradius: the core would be flat.
  const auto flat = talus::core::erode(talus::core::make_box_shape(1.0, 1.0, 0.2, 0.0), 0.1);
  EXPECT_FALSE(flat.shape);
  EXPECT_FALSE(flat.reason.empty());
}

TEST(Erosion, SliverTetrahedraGiveValidGrainsOrAreRejected) {
  // Flatter and flatter tetrahedra around the erosion limit.
  int valid = 0, rejected = 0;
  for (double h = 0.5; h > 1e-4; h *= 0.8) {
    std::vector<Eigen::Vector3d> pts = {{0, 0, 0}, {1, 0, 0}, {0.3, 1, 0}, {0.4, 0.3, h}};
    const Shape cell = talus::core::make_hull_shape(pts, 0.0);
    const auto e = talus::core::erode(cell, 0.02);
    if (!e.shape) {
      EXPECT_FALSE(e.reason.empty());
      ++rejected;
      continue;
    }
    ++valid;
    EXPECT_NO_THROW(talus::core::validate_shape(*e.shape));
    const auto p = talus::core::compute_mass_properties(*e.shape);
    EXPECT_TRUE(p.inertia.allFinite());
    EXPECT_GT(p.principal_moments.minCoeff(), 0.0);
  }
  EXPECT_GT(valid, 0);
  EXPECT_GT(rejected, 0);
}

TEST(Erosion, BadInputThrows) {
  EXPECT_THROW(talus::core::erode(talus::core::make_box_shape(1, 1, 1, 0), 0.0), std::invalid_argument);
  EXPECT_THROW(talus::core::erode(talus::core::make_sphere_shape(1.0), 0.1), std::invalid_argument);
}
