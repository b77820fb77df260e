// Stability suite: degenerate contact configurations swept by small steps
// through the degenerate point, taken through the whole step as in
// tests/polyhedra/placed_contacts_test.cpp: make_step_engine lists and
// evaluates the feature pairs and gathers the forces of t = 0, then kSteps
// steps run. Checked: the total force on the moving grain.
//
// Geometry: rounded cubes of outer edge a = 1 cm, sphero-radius r = 0.5 mm,
// core half-edge h = a/2 - r; contacts placed at overlap delta = 10 um (core
// distance d = 2 r - delta), so one contact carries F1 = Kn delta = 0.05 N
// (Kn = 5e3 N/m, the grains' 1e4 N/m in series).
//
// Continuity bound: a rigid move by ds changes each feature distance by at
// most ds and a contact normal by at most 2 ds / d, so a contact's force
// changes by at most Kn ds (1 + 2 delta / d); N contacts together by N times
// that. A change between neighbouring positions above N Kn ds (1 + 2 delta /
// d) + 1e-9 F1 is a jump.
#include "tests/polyhedra/polyhedra_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <vector>

namespace talus::test {
namespace {

constexpr double kEdge = 0.01, kR = 0.0005, kHalf = kEdge / 2 - kR;
constexpr double kDelta = 1e-5;
constexpr double kGap = 2 * kR - kDelta;
constexpr double kGrainStiffness = 1e4;
constexpr double kPairStiffness = kGrainStiffness / 2;
constexpr double kF1 = kPairStiffness * kDelta;
constexpr double kLipschitz = kPairStiffness * (1 + 2 * kDelta / kGap);  // per contact, N/m
constexpr double kRoundoff = 1e-9 * kF1;
constexpr long kSteps = 3;

Material elastic() { return make_material(kGrainStiffness, 0, 1, 0); }

SimulationSettings settings() {
  SimulationSettings s;
  s.time_step = 1e-7;
  return s;
}

bool finite_state(const HostState& h) {
  for (std::size_t i = 0; i < h.position.size(); ++i)
    if (!h.position[i].allFinite() || !h.velocity[i].allFinite() || !h.force[i].allFinite() || !h.torque[i].allFinite())
      return false;
  return true;
}

struct Sample {
  Eigen::Vector3d force, torque;  // on the grain, at t = 0
  EnergyReport energy;            // at t = 0
  bool finite;                    // forces at t = 0 and the state after kSteps
};

Sample sample(const SceneDescription& scene, int grain) {
  auto engine = make_step_engine(scene, settings()).engine;
  const HostState h = host_state(*engine);
  Sample s{h.force[grain], h.torque[grain], engine->energy(), finite_state(h)};
  s.finite = s.finite && std::isfinite(s.energy.elastic) && std::isfinite(s.energy.max_overlap);
  engine->advance(kSteps);
  s.finite = s.finite && finite_state(host_state(*engine));
  return s;
}

// A sweep of one parameter: the samples, and the neighbours whose total
// force changed by more than `lipschitz` |ds| + round-off.
struct Sweep {
  std::vector<double> at;
  std::vector<Sample> samples;
  std::vector<std::size_t> jumps;  // index k: between k - 1 and k
  double worst_jump = 0;           // largest |dF| / F1 at a jump
  double worst_excess = 0;         // largest (|dF| - bound) / F1 at a jump
  double worst_continuous = 0;     // largest |dF| / bound elsewhere
};

Sweep sweep(const std::vector<double>& at, const std::function<SceneDescription(double)>& make, int grain,
            double lipschitz) {
  Sweep out;
  out.at = at;
  for (std::size_t k = 0; k < at.size(); ++k) {
    out.samples.push_back(sample(make(at[k]), grain));
    EXPECT_TRUE(out.samples.back().finite) << "not finite at " << at[k];
    if (k == 0) continue;
    const double change = (out.samples[k].force - out.samples[k - 1].force).norm();
    const double bound = lipschitz * std::fabs(at[k] - at[k - 1]) + kRoundoff;
    if (change > bound) {
      out.jumps.push_back(k);
      out.worst_jump = std::max(out.worst_jump, change / kF1);
      out.worst_excess = std::max(out.worst_excess, (change - bound) / kF1);
    } else {
      out.worst_continuous = std::max(out.worst_continuous, change / bound);
    }
  }
  return out;
}

// 0, +-1e-15 .. +-1e-6 by decades, and a uniform grid k step, |k| <= count.
std::vector<double> through_zero(double step, int count) {
  std::vector<double> s{0};
  for (int p = -15; p <= -6; ++p) {
    s.push_back(std::pow(10.0, p));
    s.push_back(-std::pow(10.0, p));
  }
  for (int k = -count; k <= count; ++k) s.push_back(k * step);
  std::sort(s.begin(), s.end());
  s.erase(std::unique(s.begin(), s.end()), s.end());
  return s;
}

Eigen::Vector3d lowest_vertex(const SceneDescription& scene, int grain) {
  Eigen::Vector3d low = world_vertices(scene, grain).front();
  for (const auto& v : world_vertices(scene, grain))
    if (v.z() < low.z()) low = v;
  return low;
}

const Eigen::Quaterniond kRidgeAlongX(Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitX()));
const Eigen::Quaterniond kRidgeAlongY(Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitY()));

// placed_contacts_test's parallel edges: both ridges along x, the upper cube
// shifted by 3 mm (edges overlapping over [-1.5, 4.5] mm) and twisted about
// z through its centre (the crossing stays at x = 3 mm at core distance d).
SceneDescription twisted_ridges(double twist) {
  SceneDescription scene = open_scene();
  scene.materials = {elastic()};
  add_cube(scene, kEdge, kR, {0, 0, 0}, kRidgeAlongX);
  add_cube(scene, kEdge, kR, {0.003, 0, 2 * kHalf * std::sqrt(2.0) + kGap},
           Eigen::Quaterniond(Eigen::AngleAxisd(twist, Eigen::Vector3d::UnitZ())) * kRidgeAlongX);
  return scene;
}

TEST(DegenerateGeometry, TwistedParallelEdgesHandOverOnceFromTheTwoEndsToTheCrossing) {
  // Criterion: finite forces at every twist, 0 and +-1e-12 .. 1e-2 rad (5
  // per decade), then to 1.5 rad by 0.05; the total force on the upper cube
  // is 2 F1 at 0 (the two ends) and F1 at 1.5 rad (the crossing), and
  // changes between neighbouring twists by at most 2 Kn rho |dtheta| (1 + 2
  // delta / d) + 1e-9 F1 (rho = h, the farthest end from the pivot), except
  // at one hand-over per sense where it may fall by at most the factor 2.
  // The factor 2 is the line-to-point limit of docs/narrow_phase.md: two end
  // contacts hand over to one crossing contact at theta_h =
  // sqrt(kTieTolerance L / s) (L = 2 h the edge, s the lower end's distance
  // from the crossing); what was measured is in tests/stability/README.md.
  std::vector<double> angles{0};
  for (int p = -120; p <= -20; p += 2) angles.push_back(std::pow(10.0, p / 10.0));
  for (int k = 1; k <= 30; ++k) angles.push_back(0.05 * k);
  for (const double sense : {1.0, -1.0}) {
    SCOPED_TRACE(sense > 0 ? "positive twist" : "negative twist");
    const Sweep s = sweep(
        angles, [sense](double a) { return twisted_ridges(sense * a); }, 1, 2 * kLipschitz * kHalf);
    EXPECT_NEAR(s.samples.front().force.z(), 2 * kF1, 1e-9 * kF1);
    EXPECT_NEAR(s.samples.back().force.z(), kF1, 1e-9 * kF1);
    for (const Sample& x : s.samples) EXPECT_EQ(x.energy.pair_contacts, 1);
    ASSERT_LE(s.jumps.size(), 1u);
    if (s.jumps.empty()) continue;
    const std::size_t k = s.jumps.front();
    const double before = s.samples[k - 1].force.norm(), after = s.samples[k].force.norm();
    EXPECT_LE(before / after, 2 * (1 + 1e-6));
    EXPECT_GE(before / after, 1 / (2 * (1 + 1e-6)));
    // Bisect the hand-over angle.
    double lo = angles[k - 1], hi = angles[k];
    for (int n = 0; n < 30; ++n) {
      const double mid = 0.5 * (lo + hi);
      (sample(twisted_ridges(sense * mid), 1).force.z() > 1.5 * kF1 ? lo : hi) = mid;
    }
    const Sample below = sample(twisted_ridges(sense * lo), 1), above = sample(twisted_ridges(sense * hi), 1);
    std::printf(
        "twisted ridges (sense %+g): hand-over at %.6e rad, F %.9f -> %.9f F1 (ratio %.9f), "
        "|torque| %.4e -> %.4e N m; elsewhere |dF| <= %.3g of the bound\n",
        sense, lo, below.force.norm() / kF1, above.force.norm() / kF1, below.force.norm() / above.force.norm(),
        below.torque.norm(), above.torque.norm(), s.worst_continuous);
    EXPECT_GT(lo, 1e-5);
    EXPECT_LT(lo, 1e-4);
  }
}

// Lower ridge along x at y = 0 (ends at x = +-h), upper ridge along y at
// x = x_c over y in [y_c - h, y_c + h]: they cross at (x_c, 0).
SceneDescription crossed_ridges(double x_c, double y_c) {
  SceneDescription scene = open_scene();
  scene.materials = {elastic()};
  add_cube(scene, kEdge, kR, {0, 0, 0}, kRidgeAlongX);
  add_cube(scene, kEdge, kR, {x_c, y_c, 2 * kHalf * std::sqrt(2.0) + kGap}, kRidgeAlongY);
  return scene;
}

// Corner-down cube (placed_contacts_test's corner_down) with its lowest vertex
// at (x, y) at core distance d over the top face z = h of an axis-aligned cube.
SceneDescription corner_over_face(double x, double y) {
  SceneDescription scene = open_scene();
  scene.materials = {elastic()};
  add_cube(scene, kEdge, kR, {0, 0, 0});
  const Eigen::Quaterniond corner_down =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX())) *
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(0, 0, -1));
  const int corner = add_cube(scene, kEdge, kR, {0, 0, 0.03}, corner_down);
  translate(scene, corner, Eigen::Vector3d(x, y, kHalf + kGap) - lowest_vertex(scene, corner));
  return scene;
}

// One contact throughout: the sweep is continuous (no jump, N = 1), the
// force never exceeds F1 (no region counted twice) and the elastic energy
// is one contact's.
void expect_one_continuous_contact(const Sweep& s, const char* what) {
  EXPECT_TRUE(s.jumps.empty()) << what << ": jump of " << s.worst_jump << " F1 at " << s.at[s.jumps.front()];
  double low = INFINITY, high = 0;
  for (const Sample& x : s.samples) {
    EXPECT_LE(x.force.norm(), kF1 * (1 + 1e-9)) << what;
    EXPECT_LE(x.energy.elastic, 0.5 * kPairStiffness * kDelta * kDelta * (1 + 1e-9)) << what;
    low = std::min(low, x.force.norm());
    high = std::max(high, x.force.norm());
  }
  std::printf("%s: |F| in [%.9f, %.9f] F1, |dF| <= %.3g of the bound\n", what, low / kF1, high / kF1,
              s.worst_continuous);
}

TEST(DegenerateGeometry, EdgeCrossingMovedThroughAVertexIsContinuous) {
  // Criterion: the crossing of two perpendicular ridges moved through the
  // lower ridge's end, the upper ridge's end, and both ends at once (along x
  // and along the diagonal), by 0, +-1e-15 .. 1e-6 m and by 4e-7 m steps to
  // +-4 um: finite, one contact (E-E, V-E, E-V or V-V) whose force changes by
  // at most Kn ds (1 + 2 delta / d) between neighbours and never exceeds F1.
  const std::vector<double> s = through_zero(4e-7, 10);
  expect_one_continuous_contact(sweep(
                                    s, [](double v) { return crossed_ridges(kHalf + v, 0.0015); }, 1, kLipschitz),
                                "crossing over the lower end");
  expect_one_continuous_contact(sweep(
                                    s, [](double v) { return crossed_ridges(0.001, kHalf + v); }, 1, kLipschitz),
                                "crossing over the upper end");
  expect_one_continuous_contact(sweep(
                                    s, [](double v) { return crossed_ridges(kHalf + v, kHalf); }, 1, kLipschitz),
                                "end on end, along x");
  expect_one_continuous_contact(
      sweep(
          s, [](double v) { return crossed_ridges(kHalf + v, kHalf + v); }, 1, std::sqrt(2.0) * kLipschitz),
      "end on end, diagonal");
}

TEST(DegenerateGeometry, VertexMovedOverAFaceSideOrCornerIsContinuous) {
  // Criterion: a vertex moved over the side x = h of a face (at y = 0.3 mm),
  // along the side's line y = h through the face's corner, and diagonally
  // over the corner, by the same steps as above: finite, one contact (V-F,
  // V-E or V-V) continuous to Kn ds (1 + 2 delta / d) and never above F1.
  const std::vector<double> s = through_zero(4e-7, 10);
  expect_one_continuous_contact(sweep(
                                    s, [](double v) { return corner_over_face(kHalf + v, 0.0003); }, 1, kLipschitz),
                                "vertex over a side");
  expect_one_continuous_contact(sweep(
                                    s, [](double v) { return corner_over_face(kHalf + v, kHalf); }, 1, kLipschitz),
                                "vertex along a side line");
  expect_one_continuous_contact(
      sweep(
          s, [](double v) { return corner_over_face(kHalf + v, kHalf + v); }, 1, std::sqrt(2.0) * kLipschitz),
      "vertex over a corner");
}

// Equal axis-aligned cubes face on face at core distance d, the upper one
// offset by (dx, dy) and twisted about z.
SceneDescription face_on_face(double dx, double dy, double twist = 0) {
  SceneDescription scene = open_scene();
  scene.materials = {elastic()};
  add_cube(scene, kEdge, kR, {0, 0, 0});
  add_cube(scene, kEdge, kR, {dx, dy, 2 * kHalf + kGap},
           Eigen::Quaterniond(Eigen::AngleAxisd(twist, Eigen::Vector3d::UnitZ())));
  return scene;
}

TEST(DegenerateGeometry, CoincidentFacesCarryTheFourCornersAtTinyOffsets) {
  // Criterion: face exactly on face, and offset along x, y or the diagonal by
  // +-1e-15 .. 1e-6 m (decades) and 1e-10 m steps to +-1 nm, also from a
  // 1 mm x 2 mm offset: finite; the four corners of the overlap square, each
  // once: total force 4 F1 along z within 1e-9 F1, lateral force below 1e-9
  // F1, elastic energy 4 Kn delta^2 / 2 within 1e-9, and the torque that of
  // 4 F1 at the overlap's centre within 1e-9 F1 a.
  const std::vector<double> s = through_zero(1e-10, 10);
  struct Direction {
    const char* name;
    double x0, y0, ux, uy;
  };
  for (const Direction& d : {Direction{"x", 0, 0, 1, 0}, Direction{"y", 0, 0, 0, 1}, Direction{"diagonal", 0, 0, 1, 1},
                             Direction{"diagonal from (1, 2) mm", 0.001, 0.002, 1, 1}}) {
    SCOPED_TRACE(d.name);
    for (const double v : s) {
      const double dx = d.x0 + d.ux * v, dy = d.y0 + d.uy * v;
      const Sample x = sample(face_on_face(dx, dy), 1);
      EXPECT_TRUE(x.finite);
      EXPECT_NEAR(x.force.z(), 4 * kF1, 1e-9 * kF1) << v;
      EXPECT_LT(x.force.head<2>().norm(), 1e-9 * kF1) << v;
      EXPECT_NEAR(x.energy.elastic, 4 * 0.5 * kPairStiffness * kDelta * kDelta, 1e-9 * x.energy.elastic) << v;
      // Support at the overlap square's centre (dx / 2, dy / 2), height h + d / 2.
      const Eigen::Vector3d lever(-dx / 2, -dy / 2, -kHalf - kGap / 2);
      const Eigen::Vector3d torque = lever.cross(Eigen::Vector3d(0, 0, 4 * kF1));
      EXPECT_LT((x.torque - torque).norm(), 1e-9 * kF1 * kEdge) << v;
    }
  }
}

TEST(DegenerateGeometry, CoincidentFacesTwistedHandOverOnceToTheOctagon) {
  // Criterion: face on face, centred and offset by 1 mm along x, twisted
  // about the normal by 0, +-1e-15 .. 1e-2 rad (3 per decade): finite,
  // total force along z (lateral below 1e-9 F1), between 4 F1 and 8 F1; it
  // changes between neighbours by at most 8 Kn a |dtheta| (1 + 2 delta / d)
  // + 1e-9 F1, except at one hand-over per sense: 4 F1 (the square's
  // corners) up to theta_h, then up to 8 F1 centred: each
  // pair of coinciding sides, twisted, crosses in its middle, a corner of the
  // overlap octagon with the full overlap delta (the line-to-point limit of
  // docs/narrow_phase.md); theta_h = sqrt(kTieTolerance L / s) = 1.4e-5 rad
  // centred (s = h from the crossing to the nearest end, L = 2 h).
  std::vector<double> angles{0};
  for (int p = -150; p <= -20; p += 3) angles.push_back(std::pow(10.0, p / 10.0));
  for (const double dx : {0.0, 0.001}) {
    for (const double sense : {1.0, -1.0}) {
      SCOPED_TRACE(::testing::Message() << "offset " << dx << " sense " << sense);
      const auto make = [dx, sense](double a) { return face_on_face(dx, 0, sense * a); };
      const Sweep s = sweep(angles, make, 1, 8 * kLipschitz * kEdge);
      for (const Sample& x : s.samples) {
        EXPECT_LT(x.force.head<2>().norm(), 1e-9 * kF1);
        EXPECT_GE(x.force.z(), 4 * kF1 * (1 - 1e-9));
        EXPECT_LE(x.force.z(), 8 * kF1 * (1 + 1e-9));
      }
      EXPECT_NEAR(s.samples.front().force.z(), 4 * kF1, 1e-9 * kF1);
      ASSERT_LE(s.jumps.size(), 1u);
      if (s.jumps.empty()) continue;
      const std::size_t k = s.jumps.front();
      const double top = s.samples[k].force.z();
      // The first and the last angle of the hand-over (the sides need not hand over together).
      double first = angles[k - 1], last = angles[k];
      for (const bool leaving : {true, false}) {
        double lo = angles[k - 1], hi = angles[k];
        for (int n = 0; n < 25; ++n) {
          const double mid = 0.5 * (lo + hi);
          const double f = sample(make(mid), 1).force.z();
          ((leaving ? f < 4.5 * kF1 : f < top - 0.5 * kF1) ? lo : hi) = mid;
        }
        (leaving ? first : last) = hi;
      }
      std::printf("twisted faces (offset %g m, sense %+g): F 4 F1 up to %.6e rad, %.9f F1 from %.6e rad\n", dx, sense,
                  first, top / kF1, last);
    }
  }
}

// Cube core with its (+, +, +) corner cut off by a triangle of legs e (sides
// e sqrt 2): three edges of length e sqrt 2 and three of length e.
core::Shape truncated_cube(double e) {
  const double h = kHalf;
  std::vector<Eigen::Vector3d> v;
  for (int k = 0; k < 8; ++k) v.emplace_back(k & 1 ? h : -h, k & 2 ? h : -h, k & 4 ? h : -h);
  const int a = 7, b = 8, c = 9;  // on the faces y = z = h, x = z = h, x = y = h
  v[a] = Eigen::Vector3d(h - e, h, h);
  v.emplace_back(h, h - e, h);
  v.emplace_back(h, h, h - e);
  return core::make_polyhedron_shape(
      v, {{0, 4, 6, 2}, {1, 3, c, b, 5}, {0, 1, 5, 4}, {2, 6, a, c, 3}, {0, 2, 3, 1}, {4, 5, b, a, 6}, {a, b, c}}, kR);
}

// The truncated cube with its small triangle facing down (turned by 0.3 rad
// about z, then tilted about x) over the top face z = h of an axis-aligned
// cube: its lowest core vertex (or, `by_centroid`, the centroid of its three
// lowest) at (x, y) at core distance d.
SceneDescription triangle_over_face(double e, double tilt, double x, double y, bool by_centroid) {
  SceneDescription scene = open_scene();
  scene.materials = {elastic()};
  add_cube(scene, kEdge, kR, {0, 0, 0});
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitX())) *
                               Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())) *
                               Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(0, 0, -1));
  const int g = add_grain(scene, truncated_cube(e), kDensity, 0, {0, 0, 0.03}, to_array(q));
  Eigen::Vector3d anchor = lowest_vertex(scene, g);
  if (by_centroid) {
    std::vector<Eigen::Vector3d> w = world_vertices(scene, g);
    std::sort(w.begin(), w.end(), [](const Eigen::Vector3d& p, const Eigen::Vector3d& q2) { return p.z() < q2.z(); });
    anchor = Eigen::Vector3d((w[0].x() + w[1].x() + w[2].x()) / 3, (w[0].y() + w[1].y() + w[2].y()) / 3, w[0].z());
  }
  translate(scene, g, Eigen::Vector3d(x, y, kHalf + kGap) - anchor);
  return scene;
}

TEST(DegenerateGeometry, VeryShortEdgesGiveFiniteForcesAndOneContactJumpsAtMost) {
  // A cube with one corner cut by a small triangle, e = 1e-4 m (0.01 a),
  // 1e-6 m and 1e-10 m (1e-8 a), its triangle facing down over a cube's top face.
  // Criterion: finite everywhere, and
  //  - flat (tilt 0): the triangle's three corners, 3 F1 within 1e-9 F1;
  //  - tilted about x through 0 (+-1e-15 .. 1e-6 rad and 2e-4 rad steps to
  //    +-2e-3 rad): continuous, |dF| <= 3 Kn e sqrt 2 |dtheta| + 1e-9 F1
  //    (each corner's height over the lowest moves by at most e sqrt 2 dtheta);
  //  - moved flat over the face's side and over its corner (steps of e / 10
  //    to +-2 e, and the decades): |dF| <= 3 Kn ds (1 + 2 delta / d) + F1 between
  //    neighbours (at most one corner of the overlap polygon appears or goes
  //    at a time, at full overlap) and |F| <= 5 F1 (the most corners that
  //    overlap of a triangle with a face's corner has).
  // Each jump is one corner of the overlap polygon at full overlap, so the
  // force does not converge to the sharp corner's F1 as e -> 0.
  for (const double e : {1e-4, 1e-6, 1e-10}) {
    SCOPED_TRACE(::testing::Message() << "e = " << e);
    const Sample flat = sample(triangle_over_face(e, 0, 0.0005, 0.0003, false), 1);
    EXPECT_TRUE(flat.finite);
    EXPECT_NEAR(flat.force.norm(), 3 * kF1, 1e-9 * kF1);
    const Sweep tilt = sweep(
        through_zero(2e-4, 10), [e](double t) { return triangle_over_face(e, t, 0.0005, 0.0003, false); }, 1,
        3 * kPairStiffness * e * std::sqrt(2.0));
    EXPECT_TRUE(tilt.jumps.empty()) << "jump of " << tilt.worst_jump << " F1";
    const std::vector<double> s = through_zero(e / 10, 20);
    double most = 0;
    for (const bool corner : {false, true}) {
      const Sweep over = sweep(
          s, [e, corner](double v) { return triangle_over_face(e, 0, kHalf + v, corner ? kHalf + v : 0.0003, true); },
          1, (corner ? std::sqrt(2.0) : 1.0) * 3 * kLipschitz);
      EXPECT_LE(over.worst_excess, 1 + 1e-6) << (corner ? "over the corner" : "over the side");
      for (const Sample& x : over.samples) {
        EXPECT_LE(x.force.norm(), 5 * kF1 * (1 + 1e-9));
        most = std::max(most, x.force.norm() / kF1);
      }
      std::printf("short edges e = %g m over the face's %s: %zu jumps, largest %.6f F1 (%.6f F1 beyond the bound)\n", e,
                  corner ? "corner" : "side", over.jumps.size(), over.worst_jump, over.worst_excess);
    }
    std::printf("short edges e = %g m: flat %.9f F1, tilt |dF| <= %.3g of the bound, most %.6f F1\n", e,
                flat.force.norm() / kF1, tilt.worst_continuous, most);
  }
}

}  // namespace
}  // namespace talus::test
