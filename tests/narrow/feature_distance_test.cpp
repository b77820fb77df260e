// Feature distances against hand-computed closest points, run on the device:
// vertex–face inside and outside the face, edge–edge crossing, skew, parallel
// overlapping and disjoint, nearly parallel, colinear, zero-length edge,
// vertex–vertex, and the zero-length normal guard.
#include <gtest/gtest.h>

#include <cmath>

#include <kernels/feature_distance.hpp>

#include "narrow_support.hpp"

namespace {

using talus::FeatureDistance;
using talus::PointPolygonDistance;
using talus::Real;
using talus::SegmentSegmentDistance;
using talus::Vec3;

constexpr Real kTol = 1e-12;

void expect_near(const Vec3& a, const Vec3& b, Real tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

SegmentSegmentDistance segment_segment_on_device(Vec3 a0, Vec3 a1, Vec3 b0, Vec3 b1, Vec3 fallback = {0, 0, 1}) {
  talus::DeviceView<SegmentSegmentDistance[1]> out("out");
  Kokkos::parallel_for(
      "ss", Kokkos::RangePolicy<talus::ExecSpace>(0, 1),
      KOKKOS_LAMBDA(const int) { out(0) = talus::segment_segment_distance(a0, a1, b0, b1, fallback); });
  return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out)(0);
}

struct ViewLoop {
  talus::DeviceView<Vec3*> v;
  KOKKOS_INLINE_FUNCTION Vec3 operator()(int k) const { return v(k); }
};

PointPolygonDistance point_polygon_on_device(Vec3 p, Vec3 normal, const std::vector<Vec3>& loop) {
  talus::DeviceView<Vec3*> v("loop", loop.size());
  auto vh = Kokkos::create_mirror_view(v);
  for (std::size_t k = 0; k < loop.size(); ++k) vh(k) = loop[k];
  Kokkos::deep_copy(v, vh);
  const int n = static_cast<int>(loop.size());
  talus::DeviceView<PointPolygonDistance[1]> out("out");
  const ViewLoop acc{v};
  Kokkos::parallel_for(
      "pp", Kokkos::RangePolicy<talus::ExecSpace>(0, 1),
      KOKKOS_LAMBDA(const int) { out(0) = talus::point_polygon_distance(p, normal, n, acc); });
  return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out)(0);
}

FeatureDistance point_point_on_device(Vec3 p, Vec3 q, Vec3 fallback) {
  talus::DeviceView<FeatureDistance[1]> out("out");
  Kokkos::parallel_for(
      "vv", Kokkos::RangePolicy<talus::ExecSpace>(0, 1),
      KOKKOS_LAMBDA(const int) { out(0) = talus::point_point_distance(p, q, fallback); });
  return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out)(0);
}

// Unit square in z = 1, counter-clockwise seen from +z.
const std::vector<Vec3> kSquare{{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};

TEST(PointPolygon, InsideProjectsOntoFace) {
  const PointPolygonDistance r = point_polygon_on_device({0.25, 0.75, 1.3}, {0, 0, 1}, kSquare);
  EXPECT_TRUE(r.inside);
  EXPECT_NEAR(r.height, 0.3, kTol);
  EXPECT_NEAR(r.distance, 0.3, kTol);
  expect_near(r.closest, {0.25, 0.75, 1}, kTol);
}

TEST(PointPolygon, BehindThePlaneKeepsTheSign) {
  const PointPolygonDistance r = point_polygon_on_device({0.5, 0.5, 0.9}, {0, 0, 1}, kSquare);
  EXPECT_TRUE(r.inside);
  EXPECT_NEAR(r.height, -0.1, kTol);
}

TEST(PointPolygon, OnTheBoundaryCountsAsInside) {
  // Closed polygon: a projection on a side or a corner is inside.
  EXPECT_TRUE(point_polygon_on_device({1.0, 0.5, 1.2}, {0, 0, 1}, kSquare).inside);
  EXPECT_TRUE(point_polygon_on_device({1.0, 1.0, 1.2}, {0, 0, 1}, kSquare).inside);
}

TEST(PointPolygon, OutsideGivesNearestBoundaryPointAndNoContact) {
  // Beyond side x = 1: nearest point (1, 0.5, 1), distance sqrt(0.3^2 + 0.4^2).
  const PointPolygonDistance side = point_polygon_on_device({1.3, 0.5, 1.4}, {0, 0, 1}, kSquare);
  EXPECT_FALSE(side.inside);
  expect_near(side.closest, {1, 0.5, 1}, kTol);
  EXPECT_NEAR(side.distance, 0.5, kTol);
  // Beyond corner (1, 1): nearest point is the corner.
  const PointPolygonDistance corner = point_polygon_on_device({1.2, 1.1, 1.0}, {0, 0, 1}, kSquare);
  EXPECT_FALSE(corner.inside);
  expect_near(corner.closest, {1, 1, 1}, kTol);
  EXPECT_NEAR(corner.distance, std::sqrt(0.04 + 0.01), kTol);
}

TEST(SegmentSegment, CrossingEdgesMeetAtTheCrossing) {
  // a along x through the origin, b along y at height 0.2 crossing over x = 0.3.
  const SegmentSegmentDistance r = segment_segment_on_device({-1, 0, 0}, {1, 0, 0}, {0.3, -1, 0.2}, {0.3, 1, 0.2});
  EXPECT_FALSE(r.parallel);
  EXPECT_TRUE(r.valid);
  EXPECT_NEAR(r.s, 0.65, kTol);
  EXPECT_NEAR(r.t, 0.5, kTol);
  expect_near(r.p_i, {0.3, 0, 0}, kTol);
  expect_near(r.p_j, {0.3, 0, 0.2}, kTol);
  EXPECT_NEAR(r.distance, 0.2, kTol);
  expect_near(r.normal, {0, 0, 1}, kTol);
}

TEST(SegmentSegment, SkewEdgesClampToAnEndpoint) {
  // The lines' closest points lie beyond a1 = (1,0,0) (at s = 2): the closest
  // pair of the segments is a1 and its foot (2, 0, 0.5) on b, distance
  // sqrt(1 + 0.25).
  const SegmentSegmentDistance r = segment_segment_on_device({0, 0, 0}, {1, 0, 0}, {2, -1, 0.5}, {2, 1, 0.5});
  EXPECT_NEAR(r.s, 1.0, kTol);
  EXPECT_NEAR(r.t, 0.5, kTol);
  EXPECT_NEAR(r.distance, std::sqrt(1.25), kTol);
  // A genuinely skew pair with interior closest points: a along x, b along
  // (0,1,1) through (0.5, 0, 1): closest points (0.5,0,0) and (0.5,-0.5,0.5).
  const SegmentSegmentDistance skew = segment_segment_on_device({0, 0, 0}, {1, 0, 0}, {0.5, -1, 0}, {0.5, 1, 2});
  EXPECT_NEAR(skew.s, 0.5, kTol);
  EXPECT_NEAR(skew.t, 0.25, kTol);
  expect_near(skew.p_j, {0.5, -0.5, 0.5}, kTol);
  EXPECT_NEAR(skew.distance, std::sqrt(0.5), kTol);
}

TEST(SegmentSegment, ParallelOverlapGivesMidpointOfOverlap) {
  // a = [0, 2] on x, b = [1, 3] on x at y = 0.1: overlap [1, 2], midpoint 1.5.
  const SegmentSegmentDistance r = segment_segment_on_device({0, 0, 0}, {2, 0, 0}, {1, 0.1, 0}, {3, 0.1, 0});
  EXPECT_TRUE(r.parallel);
  EXPECT_TRUE(r.overlap);
  EXPECT_NEAR(r.s, 0.75, kTol);
  EXPECT_NEAR(r.t, 0.25, kTol);
  expect_near(r.p_i, {1.5, 0, 0}, kTol);
  expect_near(r.p_j, {1.5, 0.1, 0}, kTol);
  EXPECT_NEAR(r.distance, 0.1, kTol);
  // Reversed direction of b: same points.
  const SegmentSegmentDistance rev = segment_segment_on_device({0, 0, 0}, {2, 0, 0}, {3, 0.1, 0}, {1, 0.1, 0});
  expect_near(rev.p_i, r.p_i, kTol);
  expect_near(rev.p_j, r.p_j, kTol);
}

TEST(SegmentSegment, ParallelDisjointGivesNearestEndpoints) {
  const SegmentSegmentDistance r = segment_segment_on_device({0, 0, 0}, {1, 0, 0}, {1.5, 0.2, 0}, {3, 0.2, 0});
  EXPECT_TRUE(r.parallel);
  EXPECT_FALSE(r.overlap);
  expect_near(r.p_i, {1, 0, 0}, kTol);
  expect_near(r.p_j, {1.5, 0.2, 0}, kTol);
  EXPECT_NEAR(r.distance, std::sqrt(0.25 + 0.04), kTol);
  const SegmentSegmentDistance before = segment_segment_on_device({0, 0, 0}, {1, 0, 0}, {-2, 0.2, 0}, {-0.5, 0.2, 0});
  expect_near(before.p_i, {0, 0, 0}, kTol);
  expect_near(before.p_j, {-0.5, 0.2, 0}, kTol);
}

TEST(SegmentSegment, NearlyParallelMatchesParallelContinuously) {
  const SegmentSegmentDistance exact = segment_segment_on_device({0, 0, 0}, {2, 0, 0}, {1, 0.1, 0}, {3, 0.1, 0});
  for (const Real angle : {1e-12, 1e-9, 1e-7}) {
    // b turned by `angle` about its own midpoint in the xy plane and out of it.
    const Vec3 half{std::cos(angle), std::sin(angle), 0};
    const SegmentSegmentDistance in_plane =
        segment_segment_on_device({0, 0, 0}, {2, 0, 0}, Vec3{2, 0.1, 0} - half, Vec3{2, 0.1, 0} + half);
    const Vec3 tilt{std::cos(angle), 0, std::sin(angle)};
    const SegmentSegmentDistance out_of_plane =
        segment_segment_on_device({0, 0, 0}, {2, 0, 0}, Vec3{2, 0.1, 0} - tilt, Vec3{2, 0.1, 0} + tilt);
    for (const SegmentSegmentDistance* r : {&in_plane, &out_of_plane}) {
      EXPECT_TRUE(r->parallel) << angle;
      EXPECT_TRUE(std::isfinite(r->distance));
      // Differences of the order of the angle times the edge length.
      expect_near(r->p_i, exact.p_i, 4 * angle + kTol);
      expect_near(r->p_j, exact.p_j, 4 * angle + kTol);
      EXPECT_NEAR(r->distance, exact.distance, 4 * angle + kTol);
      expect_near(r->normal, exact.normal, 100 * angle + kTol);
    }
  }
}

TEST(SegmentSegment, ColinearOverlapIsParallelWithZeroDistanceAndGuardedNormal) {
  const Vec3 fallback{0, 0, 2};
  const SegmentSegmentDistance r = segment_segment_on_device({0, 0, 0}, {2, 0, 0}, {1, 0, 0}, {4, 0, 0}, fallback);
  EXPECT_TRUE(r.parallel);
  expect_near(r.p_i, {1.5, 0, 0}, kTol);
  EXPECT_NEAR(r.distance, 0, kTol);
  EXPECT_TRUE(r.valid);
  expect_near(r.normal, {0, 0, 1}, kTol);  // the fallback, normalized: no NaN
  const SegmentSegmentDistance no_fallback =
      segment_segment_on_device({0, 0, 0}, {2, 0, 0}, {1, 0, 0}, {4, 0, 0}, {0, 0, 0});
  EXPECT_FALSE(no_fallback.valid);
  EXPECT_TRUE(std::isfinite(no_fallback.normal.x) && std::isfinite(no_fallback.normal.y) &&
              std::isfinite(no_fallback.normal.z));
}

TEST(SegmentSegment, ZeroLengthEdgeIsAPoint) {
  // b degenerates to the point (0.5, 0.3, 0): the distance to a is 0.3.
  const SegmentSegmentDistance r = segment_segment_on_device({0, 0, 0}, {1, 0, 0}, {0.5, 0.3, 0}, {0.5, 0.3, 0});
  EXPECT_TRUE(r.valid);
  EXPECT_NEAR(r.s, 0.5, kTol);
  expect_near(r.p_j, {0.5, 0.3, 0}, kTol);
  EXPECT_NEAR(r.distance, 0.3, kTol);
  expect_near(r.normal, {0, 1, 0}, kTol);
  const SegmentSegmentDistance both = segment_segment_on_device({1, 1, 1}, {1, 1, 1}, {1, 1, 2}, {1, 1, 2});
  EXPECT_NEAR(both.distance, 1.0, kTol);
}

TEST(PointPoint, DistanceAndNormalWithGuard) {
  const FeatureDistance r = point_point_on_device({1, 2, 3}, {1, 2, 3.5}, {1, 0, 0});
  EXPECT_NEAR(r.distance, 0.5, kTol);
  expect_near(r.normal, {0, 0, 1}, kTol);
  const FeatureDistance same = point_point_on_device({1, 2, 3}, {1, 2, 3}, {3, 0, 0});
  EXPECT_TRUE(same.valid);
  expect_near(same.normal, {1, 0, 0}, kTol);
  EXPECT_FALSE(point_point_on_device({1, 2, 3}, {1, 2, 3}, {0, 0, 0}).valid);
}

}  // namespace
