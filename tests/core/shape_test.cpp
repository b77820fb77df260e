// Shape construction: boxes, hulls, spheres, face loops; the layout contract.
#include "core/shape.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using talus::core::Shape;

namespace {

void expect_outward_ccw(const Shape& s) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : s.vertices) mean += v;
  mean /= static_cast<double>(s.vertices.size());
  for (const auto& f : s.faces) {
    EXPECT_NEAR(f.normal.norm(), 1.0, 1e-14);
    EXPECT_LT(f.normal.dot(mean), f.offset);  // interior point is inside every face plane
    // Right-hand rule over the loop reproduces the outward normal.
    Eigen::Vector3d newell = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < f.loop.size(); ++i)
      newell += s.vertices[f.loop[i]].cross(s.vertices[f.loop[(i + 1) % f.loop.size()]]);
    EXPECT_GT(newell.normalized().dot(f.normal), 1.0 - 1e-12);
  }
}

}  // namespace

TEST(Shape, BoxHasEightVerticesTwelveEdgesSixOutwardFaces) {
  const Shape s = talus::core::make_box_shape(1.0, 2.0, 3.0, 0.1);
  EXPECT_EQ(s.vertices.size(), 8u);
  EXPECT_EQ(s.edges.size(), 12u);
  EXPECT_EQ(s.faces.size(), 6u);
  EXPECT_DOUBLE_EQ(s.sphero_radius, 0.1);
  expect_outward_ccw(s);
  for (const auto& f : s.faces) {
    // Each face plane is at the half-extent along its axis.
    const Eigen::Vector3d half(0.5, 1.0, 1.5);
    EXPECT_NEAR(f.offset, f.normal.cwiseAbs().dot(half), 1e-15);
  }
  EXPECT_NO_THROW(talus::core::validate_shape(s));
  EXPECT_NEAR(talus::core::core_diameter(s), std::sqrt(14.0), 1e-15);  // space diagonal
}

TEST(Shape, BadBoxAndSphereInputsThrow) {
  EXPECT_THROW(talus::core::make_box_shape(0.0, 1.0, 1.0, 0.1), std::invalid_argument);
  EXPECT_THROW(talus::core::make_box_shape(1.0, 1.0, 1.0, -0.1), std::invalid_argument);
  EXPECT_THROW(talus::core::make_sphere_shape(0.0), std::invalid_argument);
}

TEST(Shape, SphereIsASingleVertexCore) {
  const Shape s = talus::core::make_sphere_shape(0.3, Eigen::Vector3d(1, 2, 3));
  EXPECT_TRUE(s.is_sphere());
  EXPECT_TRUE(s.edges.empty());
  EXPECT_TRUE(s.faces.empty());
  EXPECT_NO_THROW(talus::core::validate_shape(s));
}

TEST(Shape, HullOfCubeCornersAndInteriorPointsIsTheCube) {
  std::vector<Eigen::Vector3d> pts;
  for (int k = 0; k < 8; ++k) pts.emplace_back(k & 1 ? 1.0 : 0.0, k & 2 ? 1.0 : 0.0, k & 4 ? 1.0 : 0.0);
  std::mt19937_64 rng(7);
  for (int i = 0; i < 20; ++i)
    pts.emplace_back(0.1 + 0.8 * (rng() >> 11) * 0x1.0p-53, 0.1 + 0.8 * (rng() >> 11) * 0x1.0p-53,
                     0.1 + 0.8 * (rng() >> 11) * 0x1.0p-53);
  const Shape s = talus::core::make_hull_shape(pts, 0.05);
  EXPECT_EQ(s.vertices.size(), 8u);
  EXPECT_EQ(s.edges.size(), 12u);
  EXPECT_EQ(s.faces.size(), 6u);
  // Hull vertices snap to the input corners exactly.
  for (const auto& v : s.vertices) {
    EXPECT_TRUE(v.x() == 0.0 || v.x() == 1.0);
    EXPECT_TRUE(v.y() == 0.0 || v.y() == 1.0);
    EXPECT_TRUE(v.z() == 0.0 || v.z() == 1.0);
  }
  expect_outward_ccw(s);
}

TEST(Shape, HullOfRandomPointsContainsThemAll) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 40; ++i) {
      Eigen::Vector3d p;
      for (int a = 0; a < 3; ++a) p[a] = 2.0 * ((rng() >> 11) * 0x1.0p-53) - 1.0;
      pts.push_back(p.normalized() * (0.5 + 0.5 * ((rng() >> 11) * 0x1.0p-53)));
    }
    const Shape s = talus::core::make_hull_shape(pts, 0.0);
    EXPECT_EQ(static_cast<long>(s.vertices.size()) - static_cast<long>(s.edges.size()) +
                  static_cast<long>(s.faces.size()),
              2);
    for (const auto& p : pts)
      for (const auto& f : s.faces) EXPECT_LE(f.normal.dot(p), f.offset + 1e-12);
    // Every hull vertex is one of the input points.
    for (const auto& v : s.vertices) {
      bool found = false;
      for (const auto& p : pts) found = found || (p == v);
      EXPECT_TRUE(found);
    }
    expect_outward_ccw(s);
  }
}

TEST(Shape, DegeneratePointSetsAreRejectedWithAReason) {
  const std::vector<Eigen::Vector3d> flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.5, 0}};
  EXPECT_THROW(talus::core::make_hull_shape(flat, 0.1), std::invalid_argument);
  const std::vector<Eigen::Vector3d> three = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_THROW(talus::core::make_hull_shape(three, 0.1), std::invalid_argument);
  try {
    talus::core::make_hull_shape(flat, 0.1);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("coplanar"), std::string::npos);
  }
}

TEST(Shape, PolyhedronLoopsAreReorientedOutward) {
  // Tetrahedron with every loop given clockwise from outside.
  std::vector<Eigen::Vector3d> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const std::vector<std::vector<int>> loops = {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 2}};
  const Shape s = talus::core::make_polyhedron_shape(v, loops, 0.0);
  expect_outward_ccw(s);
  EXPECT_EQ(s.edges.size(), 6u);
}

TEST(Shape, OpenOrBrokenPolyhedraAreRejected) {
  std::vector<Eigen::Vector3d> v = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  // A face missing: not closed.
  EXPECT_THROW(talus::core::make_polyhedron_shape(v, {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}}, 0.0), std::invalid_argument);
  // Index out of range.
  EXPECT_THROW(talus::core::make_polyhedron_shape(v, {{0, 1, 2}, {0, 3, 1}, {0, 2, 3}, {1, 3, 9}}, 0.0),
               std::invalid_argument);
  // Non-planar "face": a square loop with one corner lifted.
  std::vector<Eigen::Vector3d> w = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.3}, {0, 1, 0}, {0.5, 0.5, 1}};
  EXPECT_THROW(
      talus::core::make_polyhedron_shape(w, {{0, 3, 2, 1}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}}, 0.0),
      std::invalid_argument);
}

TEST(Shape, MemoryIsAccounted) {
  const Shape s = talus::core::make_box_shape(1.0, 1.0, 1.0, 0.1);
  EXPECT_GE(talus::core::shape_memory_bytes(s), sizeof(Shape) + 8 * sizeof(Eigen::Vector3d) + 12 * 8 + 24 * 4);
}
