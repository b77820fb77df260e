// Feature-pair listing and the exclusive rules on placed cubes and spheres,
// run on the device: flat face-to-face contacts give each corner of the
// overlap polygon once, crossed edges one E–E, a corner on a face one F–V,
// parallel edges one E–E at the middle, a sphere one contact on a face, edge or
// corner, a cube on a plane its four bottom vertices; culling removes most
// exact tests; count/scan/fill over many pairs matches one pair at a time.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "narrow_support.hpp"

namespace {

using namespace narrow_test;
using talus::FeatureKind;
using talus::GrainPose;

constexpr Real kR = 0.05;       // sphero-radius of every grain here
constexpr Real kMargin = 0.02;  // listing margin
constexpr Real kGap = 0.06;     // core gap of the placed contacts: overlap 0.04
constexpr Real kTol = 1e-12;

// Shapes: 0, 1, 2 unit cubes (each grain its own shape), 3 a sphere. Built in
// each test (device views must not outlive Kokkos).
talus::ShapeTable make_table() {
  return talus::build_shape_table({cube_core(1, kR), cube_core(1, kR), cube_core(1, kR), point_core(kR)});
}

class FeaturePairs : public ::testing::Test {
 protected:
  std::vector<Contact> contacts_between(const GrainPose& a, const GrainPose& b) const {
    return active_contacts(list_on_device(table, a, b, kMargin));
  }
  talus::ShapeTable table = make_table();
};

int cube_edge(int a, int b) {
  const talus::ShapeCoreInput c = cube_core(1, kR);
  for (std::size_t e = 0; e < c.edges.size(); ++e)
    if ((c.edges[e][0] == a && c.edges[e][1] == b) || (c.edges[e][0] == b && c.edges[e][1] == a))
      return static_cast<int>(e);
  return -1;
}

constexpr int kFaceMinusZ = 4, kFacePlusZ = 5;


struct Expected {
  FeatureKind kind;
  int fi, fj;
  Vec3 point;
  Real overlap = -1;  // -1: the common overlap given to expect_contacts
};

// The contacts equal the expected set (in any order), each with normal `n`
// and overlap `overlap`.
std::string describe(const std::vector<Contact>& got) {
  std::ostringstream os;
  for (const Contact& c : got)
    os << " [kind " << static_cast<int>(talus::feature_pair_kind(c.id)) << " (" << talus::feature_pair_i(c.id) << ","
       << talus::feature_pair_j(c.id) << ") at " << c.geometry.point.x << " " << c.geometry.point.y << " "
       << c.geometry.point.z << " overlap " << c.geometry.overlap << "]";
  return os.str();
}

void expect_contacts(const std::vector<Contact>& got, std::vector<Expected> want, const Vec3& n, Real overlap,
                     Real tol = kTol) {
  ASSERT_EQ(got.size(), want.size()) << describe(got);
  for (const Contact& c : got) {
    const auto it = std::find_if(want.begin(), want.end(), [&](const Expected& e) {
      return talus::make_feature_pair_id(e.kind, e.fi, e.fj) == c.id;
    });
    ASSERT_NE(it, want.end()) << "unexpected contact kind " << static_cast<int>(talus::feature_pair_kind(c.id)) << " ("
                              << talus::feature_pair_i(c.id) << ", " << talus::feature_pair_j(c.id) << ")";
    EXPECT_NEAR(c.geometry.point.x, it->point.x, tol);
    EXPECT_NEAR(c.geometry.point.y, it->point.y, tol);
    EXPECT_NEAR(c.geometry.point.z, it->point.z, tol);
    EXPECT_NEAR(c.geometry.normal.x, n.x, tol);
    EXPECT_NEAR(c.geometry.normal.y, n.y, tol);
    EXPECT_NEAR(c.geometry.normal.z, n.z, tol);
    EXPECT_NEAR(c.geometry.overlap, it->overlap < 0 ? overlap : it->overlap, tol);
    want.erase(it);
  }
}

// Cube B on cube A, face on face, offset (dx, dy): the overlap rectangle is
// [dx - 0.5, 0.5] x [dy - 0.5, 0.5] for dx, dy >= 0. Its corners are the
// contacts; the overlap-weighted support is the rectangle's centre.
TEST_F(FeaturePairs, FaceOnFaceGivesEachCornerOfTheOverlapOnce) {
  const Real dx = 0.3, dy = 0.2, z = 0.5 + kGap / 2;
  const GrainPose a{{0, 0, 0}, kIdentity, 0}, b{{dx, dy, 1 + kGap}, kIdentity, 1};
  const std::vector<Contact> got = contacts_between(a, b);
  expect_contacts(got,
                  {{FeatureKind::VertexFace, 7, kFaceMinusZ, {0.5, 0.5, z}},
                   {FeatureKind::FaceVertex, kFacePlusZ, 0, {dx - 0.5, dy - 0.5, z}},
                   {FeatureKind::EdgeEdge, cube_edge(5, 7), cube_edge(0, 1), {0.5, dy - 0.5, z}},
                   {FeatureKind::EdgeEdge, cube_edge(6, 7), cube_edge(0, 2), {dx - 0.5, 0.5, z}}},
                  {0, 0, 1}, 2 * kR - kGap);
  Real sum = 0;
  Vec3 support{0, 0, 0};
  for (const Contact& c : got) {
    sum += c.geometry.overlap;
    support += c.geometry.overlap * c.geometry.point;
  }
  EXPECT_NEAR(sum, 4 * (2 * kR - kGap), kTol);
  EXPECT_NEAR(support.x / sum, dx / 2, kTol);
  EXPECT_NEAR(support.y / sum, dy / 2, kTol);
}

TEST_F(FeaturePairs, FaceOnFaceWithAlignedSidesCountsTiesOnce) {
  // Offset along x only: B's vertices lie exactly on A's sides y = +-0.5 and
  // A's vertices exactly on B's; the parallel edges y = +-0.5 lie over faces.
  const Real dx = 0.3, z = 0.5 + kGap / 2;
  const GrainPose a{{0, 0, 0}, kIdentity, 0}, b{{dx, 0, 1 + kGap}, kIdentity, 1};
  expect_contacts(contacts_between(a, b),
                  {{FeatureKind::VertexFace, 5, kFaceMinusZ, {0.5, -0.5, z}},
                   {FeatureKind::VertexFace, 7, kFaceMinusZ, {0.5, 0.5, z}},
                   {FeatureKind::FaceVertex, kFacePlusZ, 0, {dx - 0.5, -0.5, z}},
                   {FeatureKind::FaceVertex, kFacePlusZ, 2, {dx - 0.5, 0.5, z}}},
                  {0, 0, 1}, 2 * kR - kGap);
}

TEST_F(FeaturePairs, StackedAlignedCubesCountCoincidentCornersOnce) {
  const Real z = 0.5 + kGap / 2;
  const GrainPose a{{0, 0, 0}, kIdentity, 0}, b{{0, 0, 1 + kGap}, kIdentity, 1};
  expect_contacts(contacts_between(a, b),
                  {{FeatureKind::VertexFace, 4, kFaceMinusZ, {-0.5, -0.5, z}},
                   {FeatureKind::VertexFace, 5, kFaceMinusZ, {0.5, -0.5, z}},
                   {FeatureKind::VertexFace, 6, kFaceMinusZ, {-0.5, 0.5, z}},
                   {FeatureKind::VertexFace, 7, kFaceMinusZ, {0.5, 0.5, z}}},
                  {0, 0, 1}, 2 * kR - kGap);
}

TEST_F(FeaturePairs, FaceOnFaceIsFrameIndependent) {
  // The generic offset contact turned as a whole by random rotations: still
  // exactly the four corners, same overlaps, support at the rotated centre.
  std::mt19937 rng(12345);
  std::normal_distribution<Real> gauss(0, 1);
  const Real dx = 0.3, dy = 0.2;
  for (int trial = 0; trial < 20; ++trial) {
    const Quat q = talus::normalized({gauss(rng), gauss(rng), gauss(rng), gauss(rng)});
    const Vec3 shift{gauss(rng), gauss(rng), gauss(rng)};
    const GrainPose a{shift, q, 0}, b{shift + talus::rotate(q, {dx, dy, 1 + kGap}), q, 1};
    const std::vector<Contact> got = contacts_between(a, b);
    ASSERT_EQ(got.size(), 4u) << "trial " << trial;
    Real sum = 0;
    Vec3 support{0, 0, 0};
    for (const Contact& c : got) {
      EXPECT_NEAR(c.geometry.overlap, 2 * kR - kGap, 1e-12);
      sum += c.geometry.overlap;
      support += c.geometry.overlap * c.geometry.point;
    }
    const Vec3 centre = shift + talus::rotate(q, {dx / 2, dy / 2, 0.5 + kGap / 2});
    EXPECT_NEAR(support.x / sum, centre.x, 1e-12);
    EXPECT_NEAR(support.y / sum, centre.y, 1e-12);
    EXPECT_NEAR(support.z / sum, centre.z, 1e-12);
  }
}

TEST_F(FeaturePairs, TiltedFaceOnFaceGivesTheFourCornersWithTheirOverlaps) {
  // B turned by theta about y (its +x side lower), offset (0.2, 0.1). The
  // overlap of the faces has four corners: B's corner (-,-) inside A's face
  // (F-V), the crossing of B's y-edge at its -x side with A's side y = 0.5
  // (E-E), A's corner (+,+) under B's face (V-F) and the crossing of A's side
  // x = 0.5 with B's x-edge at y = -0.4 (E-E). Overlaps from the closed forms:
  // vertex height over a plane, distance between two lines.
  const Real theta = 0.02, xB = 0.2, yB = 0.1;
  const Real zB = 0.5 + std::cos(theta) / 2 + kGap;
  const Quat q = axis_angle({0, 1, 0}, theta);
  const GrainPose a{{0, 0, 0}, kIdentity, 0}, b{{xB, yB, zB}, q, 1};
  const Vec3 b0 = b.position + talus::rotate(q, {-0.5, -0.5, -0.5});  // B's vertex 0
  const Vec3 b1 = b.position + talus::rotate(q, {0.5, -0.5, -0.5});   // B's vertex 1
  const Vec3 nB = talus::rotate(q, {0, 0, -1});                        // B's bottom normal
  // F-V at B's vertex 0: height over A's top z = 0.5, normal +z.
  const Real overlap_fv = 2 * kR - (b0.z - 0.5);
  // E-E (A's {6,7} along x at y = z = 0.5, B's {0,2} along y): normal +z.
  const Real overlap_ee1 = 2 * kR - (b0.z - 0.5);
  // V-F at A's vertex 7 = (0.5, 0.5, 0.5): height over B's bottom plane.
  const Real overlap_vf = 2 * kR - talus::dot(nB, Vec3{0.5, 0.5, 0.5} - b0);
  // E-E (A's {5,7} along y at x = z = 0.5, B's {0,1}): line distance.
  const Vec3 perp = talus::cross(Vec3{0, 1, 0}, b1 - b0);
  const Real overlap_ee2 = 2 * kR - std::fabs(talus::dot(Vec3{0.5, 0, 0.5} - b0, perp)) / talus::norm(perp);
  const std::vector<Contact> got = contacts_between(a, b);
  ASSERT_EQ(got.size(), 4u) << describe(got);
  struct Want {
    talus::FeaturePairId id;
    Real overlap;
    Real x, y;  // contact point, within the tilt's shift of the corner
  };
  const std::vector<Want> want{
      {talus::make_feature_pair_id(FeatureKind::FaceVertex, kFacePlusZ, 0), overlap_fv, b0.x, b0.y},
      {talus::make_feature_pair_id(FeatureKind::EdgeEdge, cube_edge(6, 7), cube_edge(0, 2)), overlap_ee1, b0.x, 0.5},
      {talus::make_feature_pair_id(FeatureKind::VertexFace, 7, kFaceMinusZ), overlap_vf, 0.5, 0.5},
      {talus::make_feature_pair_id(FeatureKind::EdgeEdge, cube_edge(5, 7), cube_edge(0, 1)), overlap_ee2, 0.5, b0.y},
  };
  Real sum = 0, got_sum = 0;
  for (const Want& w : want) {
    const auto it = std::find_if(got.begin(), got.end(), [&](const Contact& c) { return c.id == w.id; });
    ASSERT_NE(it, got.end()) << describe(got);
    EXPECT_NEAR(it->geometry.overlap, w.overlap, 1e-12);
    EXPECT_NEAR(it->geometry.point.x, w.x, kGap * theta);
    EXPECT_NEAR(it->geometry.point.y, w.y, 1e-12);
    sum += w.overlap;
    got_sum += it->geometry.overlap;
  }
  EXPECT_NEAR(got_sum, sum, 1e-12);
  // The lower (+x) side carries more: linear in the tilt.
  EXPECT_GT(overlap_vf, overlap_fv + 0.5 * theta);
}

TEST_F(FeaturePairs, AlignedTiesStayExclusiveInAnyFrame) {
  // The tie cases (aligned sides, coincident corners) turned as a whole: the
  // exact ties become roundoff-level near-ties; the count must stay 4.
  std::mt19937 rng(777);
  std::normal_distribution<Real> gauss(0, 1);
  int bad = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const Quat q = talus::normalized({gauss(rng), gauss(rng), gauss(rng), gauss(rng)});
    const Vec3 shift{gauss(rng), gauss(rng), gauss(rng)};
    for (const Vec3 offset : {Vec3{0.3, 0, 1 + kGap}, Vec3{0, 0, 1 + kGap}, Vec3{0.3, 0.2, 1 + kGap}}) {
      const GrainPose a{shift, q, 0}, b{shift + talus::rotate(q, offset), q, 1};
      const std::vector<Contact> got = contacts_between(a, b);
      if (got.size() != 4u) {
        ++bad;
        if (bad < 6) std::cout << "offset " << offset.x << " " << offset.y << ":" << describe(got) << "\n";
      }
    }
  }
  EXPECT_EQ(bad, 0);
}

TEST_F(FeaturePairs, EdgeLyingOnAFaceGivesItsEndInsideAndItsCrossingOnce) {
  // B turned 45 deg about x lies on its ridge {0,1} (along x, from x = -0.4 to
  // 0.6) on A's top face: the ridge's end inside the face (F-V) and its
  // crossing of A's side x = 0.5 (E-E); no parallel E-E, no second count.
  const Real h = std::sqrt(2.0) / 2, z = 0.5 + kGap / 2;
  const GrainPose a{{0, 0, 0}, kIdentity, 0}, b{{0.1, 0.2, 0.5 + h + kGap}, axis_angle({1, 0, 0}, kPi / 4), 1};
  expect_contacts(contacts_between(a, b),
                  {{FeatureKind::FaceVertex, kFacePlusZ, 0, {-0.4, 0.2, z}},
                   {FeatureKind::EdgeEdge, cube_edge(5, 7), cube_edge(0, 1), {0.5, 0.2, z}}},
                  {0, 0, 1}, 2 * kR - kGap, 1e-12);
}

TEST_F(FeaturePairs, CrossedEdgesGiveOneEdgeEdgeContact) {
  // A turned 45 deg about x: ridge {6,7} along x on top at z = sqrt(2)/2.
  // B turned 45 deg about y: ridge {1,3} along y underneath.
  const Real h = std::sqrt(2.0) / 2;
  const GrainPose a{{0, 0, 0}, axis_angle({1, 0, 0}, kPi / 4), 0};
  const GrainPose b{{0, 0, 2 * h + kGap}, axis_angle({0, 1, 0}, kPi / 4), 1};
  expect_contacts(contacts_between(a, b),
                  {{FeatureKind::EdgeEdge, cube_edge(6, 7), cube_edge(1, 3), {0, 0, h + kGap / 2}}}, {0, 0, 1},
                  2 * kR - kGap, 1e-12);
}

TEST_F(FeaturePairs, CornerPressedIntoAFaceGivesOneFaceVertexContact) {
  // B turned so that its vertex 0 (-,-,-) points straight down.
  const Vec3 d{-1 / std::sqrt(3.0), -1 / std::sqrt(3.0), -1 / std::sqrt(3.0)};
  const Vec3 down{0, 0, -1};
  const Quat q = axis_angle(talus::cross(d, down), std::acos(talus::dot(d, down)));
  const Real reach = std::sqrt(3.0) / 2;
  const GrainPose a{{0, 0, 0}, kIdentity, 0}, b{{0.1, -0.05, 0.5 + reach + kGap}, q, 1};
  expect_contacts(contacts_between(a, b), {{FeatureKind::FaceVertex, kFacePlusZ, 0, {0.1, -0.05, 0.5 + kGap / 2}}},
                  {0, 0, 1}, 2 * kR - kGap, 1e-12);
}

TEST_F(FeaturePairs, CornerPressedOntoARidgeGivesOneEdgeVertexContact) {
  const Real h = std::sqrt(2.0) / 2;
  const Vec3 d{-1 / std::sqrt(3.0), -1 / std::sqrt(3.0), -1 / std::sqrt(3.0)};
  const Vec3 down{0, 0, -1};
  const Quat q = axis_angle(talus::cross(d, down), std::acos(talus::dot(d, down)));
  const Real reach = std::sqrt(3.0) / 2;
  const GrainPose a{{0, 0, 0}, axis_angle({1, 0, 0}, kPi / 4), 0};
  const GrainPose b{{0.2, 0, h + reach + kGap}, q, 1};
  expect_contacts(contacts_between(a, b), {{FeatureKind::EdgeVertex, cube_edge(6, 7), 0, {0.2, 0, h + kGap / 2}}},
                  {0, 0, 1}, 2 * kR - kGap, 1e-12);
}

TEST_F(FeaturePairs, ParallelEdgesGiveAContactAtEachEndOfTheOverlap) {
  // Both cubes turned 45 deg about z: a vertical edge of each faces the other
  // along x (A's {1,5} at x = h, B's {2,6} at x = h + gap). B shifted up by
  // dz overlaps the edges over [dz - 1/2, 1/2]: one contact at each end of the
  // overlap, normal +x, as an edge lying on a face gives its two ends. At
  // dz = 0.3 the ends are B's vertex 2 inside A's edge (E-V) and A's vertex 5
  // inside B's edge (V-E); at dz = 0 they coincide in pairs (V-V). The same
  // when B is tilted by 1e-9 rad (nearly parallel), up to the tilt's turn of
  // the normals (1e-9 * 0.5 / gap).
  const Real h = std::sqrt(2.0) / 2;
  const Quat q = axis_angle({0, 0, 1}, kPi / 4);
  const Real x = h + kGap / 2, overlap = 2 * kR - kGap;
  for (const Real tilt : {0.0, 1e-9}) {
    const Real tol = tilt == 0 ? 1e-12 : 1e-7;
    const GrainPose a{{0, 0, 0}, q, 0};
    const GrainPose shifted{{2 * h + kGap, 0, 0.3}, axis_angle({1, 0, 0}, tilt) * q, 1};
    expect_contacts(contacts_between(a, shifted),
                    {{FeatureKind::EdgeVertex, cube_edge(1, 5), 2, {x, 0, -0.2}},
                     {FeatureKind::VertexEdge, 5, cube_edge(2, 6), {x, 0, 0.5}}},
                    {1, 0, 0}, overlap, tol);
    const GrainPose level{{2 * h + kGap, 0, 0}, axis_angle({1, 0, 0}, tilt) * q, 1};
    expect_contacts(contacts_between(a, level),
                    {{FeatureKind::VertexVertex, 1, 2, {x, 0, -0.5}}, {FeatureKind::VertexVertex, 5, 6, {x, 0, 0.5}}},
                    {1, 0, 0}, overlap, tol);
  }
}

// Ridge on ridge: both cubes turned 45 deg about x, A's top ridge {6,7}
// (along x over [-1/2, 1/2], y = 0, z = h) under B's bottom ridge {0,1}
// (z = h + gap, shifted by 0.3 along x: the edges overlap over [-0.2, 0.5]),
// then B turned by `angle` about `axis` through the point of its ridge above
// x = 0.3. The overlap ends are A's vertex 7 inside B's edge (V-E) and B's
// vertex 0 inside A's edge (E-V).
struct RidgeSweep {
  std::vector<std::vector<Contact>> contacts;  // per angle
};

RidgeSweep sweep_ridge_on_ridge(const talus::ShapeTable& table, Vec3 axis, const std::vector<Real>& angles) {
  const Real h = std::sqrt(2.0) / 2;
  const Quat ridge = axis_angle({1, 0, 0}, kPi / 4);
  const GrainPose a{{0, 0, 0}, ridge, 0};
  const Vec3 centre{0.3, 0, 2 * h + kGap}, pivot{0.3, 0, h + kGap};
  RidgeSweep out;
  for (const Real angle : angles) {
    const Quat q = axis_angle(axis, angle);
    const GrainPose b{pivot + talus::rotate(q, centre - pivot), q * ridge, 1};
    out.contacts.push_back(active_contacts(list_on_device(table, a, b, kMargin)));
  }
  return out;
}

bool finite(const Contact& c) {
  const talus::PolyhedralContactGeometry& g = c.geometry;
  return std::isfinite(g.overlap) && std::isfinite(g.point.x) && std::isfinite(g.point.y) && std::isfinite(g.point.z) &&
         std::isfinite(g.normal.x) && std::isfinite(g.normal.y) && std::isfinite(g.normal.z);
}

TEST_F(FeaturePairs, NearlyParallelEdgesKeepTheEndContactsAcrossTheParallelTolerance) {
  // The angle between the edges is the turn angle for the axes z and y, and
  // sqrt(2/3) or sqrt(5/7) of it for the general axes: every sweep crosses
  // kParallelSine = 1e-6 (parallel below, not parallel above), approached
  // from both sides. A rigid turn by dtheta about the pivot moves every point
  // of B's ridge by at most dtheta (its points are within 1 of the pivot), so
  // each end's core distance changes by at most dtheta and the sum of the
  // overlaps (the total normal force over Kn) by at most 2 dtheta; the
  // contact points (between the closest points, which move by at most dtheta
  // each, with the normal turned by at most dtheta / gap times half the gap)
  // by at most 2 dtheta. The old
  // rule (one parallel E-E at the middle of the overlap, two V-E/E-V ends once
  // not parallel) jumped by 2 r - gap = 0.04 in the sum and 0.35 in the points
  // at the tolerance.
  const std::vector<Real> small{0, 1e-9, 1e-7, 5e-7, 9.9e-7, 1.01e-6, 2e-6, 5e-6, 1e-5};
  std::vector<Real> wide = small;
  for (const Real a : {1e-4, 1e-3, 1e-2}) wide.push_back(a);
  struct Case {
    Vec3 axis;
    const std::vector<Real>* angles;
  };
  // Twist about the common normal (z), tilt that lifts an end (y), and
  // general axes, both senses. The pure twist keeps the two ends up to 1e-5;
  // beyond it the crossing takes over (next test).
  const std::vector<Case> cases{{{0, 0, 1}, &small}, {{0, 0, -1}, &small}, {{0, 1, 0}, &wide},
                                {{0, -1, 0}, &wide}, {{1, 1, 1}, &wide},   {{-2, 1, 3}, &wide}};
  const std::set<talus::FeaturePairId> ends{
      talus::make_feature_pair_id(FeatureKind::VertexEdge, 7, cube_edge(0, 1)),
      talus::make_feature_pair_id(FeatureKind::EdgeVertex, cube_edge(6, 7), 0)};
  for (const Case& k : cases) {
    const std::vector<Real>& angles = *k.angles;
    const RidgeSweep sweep = sweep_ridge_on_ridge(table, k.axis, angles);
    std::vector<Real> sum(angles.size(), 0);
    for (std::size_t n = 0; n < angles.size(); ++n) {
      const std::vector<Contact>& got = sweep.contacts[n];
      SCOPED_TRACE(::testing::Message() << "axis " << k.axis.x << " " << k.axis.y << " " << k.axis.z << " angle "
                                        << angles[n] << describe(got));
      ASSERT_EQ(got.size(), 2u);
      for (const Contact& c : got) {
        EXPECT_TRUE(finite(c));
        EXPECT_EQ(ends.count(c.id), 1u);
        sum[n] += c.geometry.overlap;
      }
      if (n == 0) {
        EXPECT_NEAR(sum[0], 2 * (2 * kR - kGap), 1e-12);
        continue;
      }
      const Real dtheta = angles[n] - angles[n - 1];
      EXPECT_LE(std::fabs(sum[n] - sum[n - 1]), 2 * dtheta + 1e-12);
      for (const Contact& c : got) {
        for (const Contact& before : sweep.contacts[n - 1]) {
          if (before.id != c.id) continue;
          EXPECT_LE(talus::norm(c.geometry.point - before.geometry.point), 2 * dtheta + 1e-12);
        }
      }
    }
  }
}

TEST_F(FeaturePairs, EdgesTwistedAboutTheirCommonNormalHandOverFromTheEndsToTheCrossing) {
  // The remaining line-to-point hand-over. Twisted about the common normal,
  // the edges cross at the pivot at distance gap for every angle, so the E-E
  // crossing has the full overlap 2 r - gap whatever the angle: no exclusive
  // rule can bring it in continuously. It owns the contact where its four
  // approaches() tests clear the tie tolerance, theta^2 d > kTieTolerance L
  // (d the distance of an endpoint from the crossing, at least 0.2 here, L =
  // 1): theta > 2.2e-5. Below, the two ends (sum 0.08); above, the crossing
  // alone (0.04), no NaN on either side. The crossing of nearly parallel
  // lines is ill-conditioned: its point moves by roundoff / theta^2 along x.
  const std::vector<Real> angles{1e-5, 2e-5, 2.5e-5, 1e-4, 1e-3, 1e-2, 0.1};
  const RidgeSweep sweep = sweep_ridge_on_ridge(table, {0, 0, 1}, angles);
  const Real h = std::sqrt(2.0) / 2;
  for (std::size_t n = 0; n < angles.size(); ++n) {
    const std::vector<Contact>& got = sweep.contacts[n];
    SCOPED_TRACE(::testing::Message() << "angle " << angles[n] << describe(got));
    for (const Contact& c : got) EXPECT_TRUE(finite(c));
    if (angles[n] < 2.2e-5) {
      ASSERT_EQ(got.size(), 2u);
      continue;
    }
    ASSERT_EQ(got.size(), 1u);
    EXPECT_EQ(got[0].id, talus::make_feature_pair_id(FeatureKind::EdgeEdge, cube_edge(6, 7), cube_edge(0, 1)));
    EXPECT_NEAR(got[0].geometry.overlap, 2 * kR - kGap, 1e-12);
    EXPECT_NEAR(got[0].geometry.point.x, 0.3, 1e-12 + 1e-15 / (angles[n] * angles[n]));
    EXPECT_NEAR(got[0].geometry.point.y, 0, 1e-12);
    EXPECT_NEAR(got[0].geometry.point.z, h + kGap / 2, 1e-12);
  }
}

TEST_F(FeaturePairs, OverlapEndsHandOverContinuouslyWhereTwoEndsCoincide) {
  // B's ridge (of the same length) slid along A's through the position where
  // both ends coincide: for shift > 0 the overlap [shift - 1/2, 1/2] ends at
  // B's vertex 0 inside A's edge (E-V) and A's vertex 7 inside B's (V-E); at
  // shift 0 the ends coincide in pairs (V-V); for shift < 0 the ends are A's
  // vertex 6 and B's vertex 1. Two contacts throughout, at the ends of the
  // overlap, also nearly parallel (2e-6 rad twist, beyond kParallelSine).
  const Real h = std::sqrt(2.0) / 2;
  const Quat ridge = axis_angle({1, 0, 0}, kPi / 4);
  const GrainPose a{{0, 0, 0}, ridge, 0};
  for (const Real twist : {0.0, 2e-6}) {
    for (const Real shift : {-1e-3, -1e-9, -1e-12, 0.0, 1e-12, 1e-9, 1e-3}) {
      const Quat q = axis_angle({0, 0, 1}, twist);
      const GrainPose b{{shift, 0, 2 * h + kGap}, q * ridge, 1};
      const std::vector<Contact> got = contacts_between(a, b);
      SCOPED_TRACE(::testing::Message() << "twist " << twist << " shift " << shift << describe(got));
      ASSERT_EQ(got.size(), 2u);
      bool left = false, right = false;
      for (const Contact& c : got) {
        EXPECT_TRUE(finite(c));
        EXPECT_NEAR(c.geometry.overlap, 2 * kR - kGap, 1e-9);
        const Real end = c.geometry.point.x < 0 ? std::max(-0.5, shift - 0.5) : std::min(0.5, shift + 0.5);
        EXPECT_NEAR(c.geometry.point.x, end, 1e-9);
        (c.geometry.point.x < 0 ? left : right) = true;
      }
      EXPECT_TRUE(left && right);
    }
  }
}

TEST_F(FeaturePairs, SphereOnAFaceAnEdgeOrACornerGivesOneContact) {
  // Sphere (point core, shape 3) 0.06 from the cube's core: above the top
  // face, off the edge {5,7} (x = z = 0.5) along (1,0,1), and off the corner 7
  // along (1,1,1).
  const GrainPose cube{{0, 0, 0}, kIdentity, 0};
  const Real s = kGap / std::sqrt(2.0), c = kGap / std::sqrt(3.0);
  struct Case {
    Vec3 centre;
    FeatureKind kind;
    int feature_j;
    Vec3 normal;
  };
  const std::vector<Case> cases{
      {{0.1, 0.2, 0.5 + kGap}, FeatureKind::VertexFace, kFacePlusZ, {0, 0, -1}},
      {{0.5 + s, 0.1, 0.5 + s}, FeatureKind::VertexEdge, cube_edge(5, 7), {-1 / std::sqrt(2.0), 0, -1 / std::sqrt(2.0)}},
      {{0.5 + c, 0.5 + c, 0.5 + c}, FeatureKind::VertexVertex, 7, {-1 / std::sqrt(3.0), -1 / std::sqrt(3.0), -1 / std::sqrt(3.0)}},
  };
  for (const Case& k : cases) {
    const GrainPose sphere{k.centre, kIdentity, 3};
    const std::vector<Contact> got = contacts_between(sphere, cube);
    ASSERT_EQ(got.size(), 1u) << static_cast<int>(k.kind);
    EXPECT_EQ(got[0].id, talus::make_feature_pair_id(k.kind, 0, k.feature_j));
    EXPECT_NEAR(got[0].geometry.overlap, 2 * kR - kGap, 1e-12);
    EXPECT_NEAR(got[0].geometry.normal.x, k.normal.x, 1e-12);
    EXPECT_NEAR(got[0].geometry.normal.y, k.normal.y, 1e-12);
    EXPECT_NEAR(got[0].geometry.normal.z, k.normal.z, 1e-12);
    // Equal radii: the contact point is halfway between the core points.
    const Vec3 mid = k.centre + (kGap / 2) * k.normal;
    EXPECT_NEAR(got[0].geometry.point.x, mid.x, 1e-12);
    EXPECT_NEAR(got[0].geometry.point.y, mid.y, 1e-12);
    EXPECT_NEAR(got[0].geometry.point.z, mid.z, 1e-12);
  }
}

TEST_F(FeaturePairs, TwoSpheresMeetAsVertexVertex) {
  const GrainPose s1{{0.1, 0.2, 0.3}, kIdentity, 3};
  const GrainPose s2{{0.1 + 0.6 * kGap, 0.2 + 0.8 * kGap, 0.3}, axis_angle({1, 2, 3}, 0.4), 3};
  const std::vector<Contact> got = contacts_between(s1, s2);
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, talus::make_feature_pair_id(FeatureKind::VertexVertex, 0, 0));
  EXPECT_NEAR(got[0].geometry.overlap, 2 * kR - kGap, 1e-12);
  EXPECT_NEAR(got[0].geometry.normal.x, 0.6, 1e-12);
  EXPECT_NEAR(got[0].geometry.normal.y, 0.8, 1e-12);
  EXPECT_NEAR(got[0].geometry.point.x, 0.1 + 0.3 * kGap, 1e-12);
  // Coincident centres: no direction; the pair is listed but gives no contact
  // (valid false), and nothing is NaN.
  const Listing same = list_on_device(table, s1, s1, kMargin);
  ASSERT_EQ(same.pairs.size(), 1u);
  EXPECT_FALSE(same.pairs[0].geometry.contact.valid);
  EXPECT_TRUE(std::isfinite(same.pairs[0].contact.point.x) && std::isfinite(same.pairs[0].contact.normal.x));
}

TEST_F(FeaturePairs, SphereRollingOverAnEdgeHandsOverWithoutGapOrDoubleCount) {
  // Sphere centre on a circle of radius 0.06 around the edge {5,7}, from
  // straight above the top face to straight beside the +x face: always exactly
  // one contact, of constant overlap, V-F then V-E then V-F.
  const GrainPose cube{{0, 0, 0}, kIdentity, 0};
  std::set<FeatureKind> seen;
  for (int k = 0; k <= 40; ++k) {
    const Real phi = (kPi / 2) * k / 40.0;
    const GrainPose sphere{{0.5 + kGap * std::sin(phi), 0.1, 0.5 + kGap * std::cos(phi)}, kIdentity, 3};
    const std::vector<Contact> got = contacts_between(sphere, cube);
    ASSERT_EQ(got.size(), 1u) << "phi " << phi;
    EXPECT_NEAR(got[0].geometry.overlap, 2 * kR - kGap, 1e-12);
    seen.insert(talus::feature_pair_kind(got[0].id));
  }
  EXPECT_EQ(seen.size(), 2u);  // faces and the edge
}

int full_product(const talus::ShapeCoreInput& a, const talus::ShapeCoreInput& b) {
  const int va = static_cast<int>(a.vertices.size()), ea = static_cast<int>(a.edges.size()),
            fa = static_cast<int>(a.faces.size());
  const int vb = static_cast<int>(b.vertices.size()), eb = static_cast<int>(b.edges.size()),
            fb = static_cast<int>(b.faces.size());
  return va * fb + fa * vb + ea * eb + va * eb + ea * vb + va * vb;
}

TEST_F(FeaturePairs, CullingLeavesFewExactTests) {
  const int product = full_product(cube_core(1, kR), cube_core(1, kR));
  ASSERT_EQ(product, 496);
  // Face to face, cores 0.2 apart: beyond r_i + r_j + margin = 0.12.
  const Listing apart = list_on_device(table, {{0, 0, 0}, kIdentity, 0}, {{0.3, 0.2, 1.2}, kIdentity, 1}, kMargin);
  EXPECT_EQ(apart.pairs.size(), 0u);
  EXPECT_LT(apart.exact_tests, product / 10) << apart.exact_tests;
  // Far apart: the grains' spheres cull everything.
  const Listing far = list_on_device(table, {{0, 0, 0}, kIdentity, 0}, {{3, 0, 0}, kIdentity, 1}, kMargin);
  EXPECT_EQ(far.exact_tests, 0);
  // Touching face to face: the tests stay a fraction of the product.
  const Listing touching =
      list_on_device(table, {{0, 0, 0}, kIdentity, 0}, {{0.3, 0.2, 1 + kGap}, kIdentity, 1}, kMargin);
  EXPECT_LT(touching.exact_tests, product / 3) << touching.exact_tests;
  EXPECT_GE(static_cast<int>(touching.pairs.size()), 4);
  std::cout << "[ culling  ] product " << product << ", exact tests: apart " << apart.exact_tests << ", touching "
            << touching.exact_tests << " (listed " << touching.pairs.size() << ")\n";
}

TEST_F(FeaturePairs, EveryListedPairIsWithinTheCutoffAndIdsRoundTrip) {
  const Listing l = list_on_device(table, {{0, 0, 0}, kIdentity, 0}, {{0.3, 0.2, 1 + kGap}, kIdentity, 1}, kMargin);
  for (const ListedPair& p : l.pairs) {
    EXPECT_LE(p.geometry.separation, 2 * kR + kMargin);
    const FeatureKind kind = talus::feature_pair_kind(p.id);
    EXPECT_EQ(talus::make_feature_pair_id(kind, talus::feature_pair_i(p.id), talus::feature_pair_j(p.id)), p.id);
  }
  // Ids are in the fixed listing order: strictly increasing within a kind
  // order (kind, i, j) as enumerated.
  for (std::size_t k = 1; k < l.pairs.size(); ++k) EXPECT_LT(l.pairs[k - 1].id, l.pairs[k].id);
}

// Count, exclusive scan and fill over all pairs of a few grains, on the
// device, in fixed order; must equal the one-pair listings.
struct MultiPairListing {
  std::vector<int> begin;
  std::vector<talus::FeaturePairId> ids;
};

MultiPairListing list_all_pairs(const talus::ShapeTable& t, const std::vector<GrainPose>& grains, Real margin) {
  const int n = static_cast<int>(grains.size());
  const int npairs = n * (n - 1) / 2;
  talus::DeviceView<GrainPose*> poses("poses", n);
  talus::DeviceView<int* [2]> pairs("pairs", npairs);
  auto poses_h = Kokkos::create_mirror_view(poses);
  auto pairs_h = Kokkos::create_mirror_view(pairs);
  int k = 0;
  for (int i = 0; i < n; ++i) {
    poses_h(i) = grains[i];
    for (int j = i + 1; j < n; ++j, ++k) {
      pairs_h(k, 0) = i;
      pairs_h(k, 1) = j;
    }
  }
  Kokkos::deep_copy(poses, poses_h);
  Kokkos::deep_copy(pairs, pairs_h);
  talus::DeviceView<int*> offset("offset", npairs + 1);
  Kokkos::parallel_for(
      "count", Kokkos::RangePolicy<talus::ExecSpace>(0, npairs), KOKKOS_LAMBDA(const int p) {
        offset(p) = talus::count_feature_pairs(t, poses(pairs(p, 0)), poses(pairs(p, 1)), margin).listed;
      });
  Kokkos::parallel_scan(
      "scan", Kokkos::RangePolicy<talus::ExecSpace>(0, npairs + 1),
      KOKKOS_LAMBDA(const int p, int& partial, const bool final) {
        const int c = p < npairs ? offset(p) : 0;
        if (final) offset(p) = partial;
        partial += c;
      });
  auto offset_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), offset);
  talus::DeviceView<talus::FeaturePairId*> ids("ids", offset_h(npairs));
  talus::DeviceView<int*> pair_of("pair_of", offset_h(npairs));
  talus::DeviceView<Real*> clearance("clearance", offset_h(npairs));
  talus::DeviceView<int*> ends("ends", npairs);
  Kokkos::parallel_for(
      "fill", Kokkos::RangePolicy<talus::ExecSpace>(0, npairs), KOKKOS_LAMBDA(const int p) {
        talus::polyhedral::FeaturePairListWriter writer{ids, pair_of, clearance, p, 0, offset(p)};
        talus::for_each_feature_pair(t, poses(pairs(p, 0)), poses(pairs(p, 1)), margin, writer);
        ends(p) = writer.next;
      });
  auto ids_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ids);
  auto ends_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ends);
  MultiPairListing out;
  for (int p = 0; p <= npairs; ++p) out.begin.push_back(offset_h(p));
  for (int p = 0; p < npairs; ++p) EXPECT_EQ(ends_h(p), offset_h(p + 1));
  for (std::size_t q = 0; q < ids_h.extent(0); ++q) out.ids.push_back(ids_h(q));
  return out;
}

TEST_F(FeaturePairs, CountScanFillOverManyPairsMatchesOnePairAtATime) {
  const std::vector<GrainPose> grains{
      {{0, 0, 0}, kIdentity, 0},
      {{0.3, 0.2, 1 + kGap}, kIdentity, 1},
      {{1.2, 0.1, 0.05}, axis_angle({0, 0, 1}, 0.2), 2},
      {{0.1, 0.2, -0.5 - kGap}, kIdentity, 3},
      {{0.2, 0.1, 1.5 + 2 * kGap}, axis_angle({1, 1, 0}, 0.7), 3},
  };
  const MultiPairListing all = list_all_pairs(table, grains, kMargin);
  int p = 0;
  std::size_t total = 0;
  for (std::size_t i = 0; i < grains.size(); ++i)
    for (std::size_t j = i + 1; j < grains.size(); ++j, ++p) {
      const Listing one = list_on_device(table, grains[i], grains[j], kMargin);
      ASSERT_EQ(static_cast<std::size_t>(all.begin[p + 1] - all.begin[p]), one.pairs.size());
      for (std::size_t k = 0; k < one.pairs.size(); ++k) EXPECT_EQ(all.ids[all.begin[p] + k], one.pairs[k].id);
      total += one.pairs.size();
    }
  EXPECT_GT(total, 0u);
}

TEST(PolyhedralContact, ContactPointFollowsTheRadii) {
  // Unequal radii: a = (r1^2 - r2^2 + d^2) / (2 d).
  EXPECT_NEAR(contact_point_offset_on_device(0.1, 0.05, 0.12), (0.01 - 0.0025 + 0.0144) / 0.24, kTol);
  EXPECT_NEAR(contact_point_offset_on_device(0.05, 0.05, 0.06), 0.03, kTol);
  // Equal radii, cores through each other: still the middle of the overlap.
  EXPECT_NEAR(contact_point_offset_on_device(0.05, 0.05, -0.02), -0.01, kTol);
  // Spheres that do not meet in a circle (d < |r1 - r2|): the end of the
  // overlap interval, reached continuously.
  EXPECT_NEAR(contact_point_offset_on_device(0.1, 0.05, 0.05), 0.1, kTol);
  EXPECT_NEAR(contact_point_offset_on_device(0.1, 0.05, 0.05 + 1e-12), 0.1, 1e-9);
  EXPECT_NEAR(contact_point_offset_on_device(0.1, 0.05, 0.01), 0.1, kTol);
  EXPECT_NEAR(contact_point_offset_on_device(0.05, 0.1, 0.01), 0.01 - 0.1, kTol);
}

}  // namespace
