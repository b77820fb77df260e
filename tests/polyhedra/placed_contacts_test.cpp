// Placed configurations of two rounded cubes (and two spheres, and a cube on a
// plane) whose contacts (one, or the two ends of parallel edges) have
// hand-computed forces and torques, taken through the whole step:
// make_step_engine lists the candidate pairs and
// feature pairs, evaluates them with the contact law and gathers them per
// grain (the forces of t = 0 that prime the first kick).
//
// Geometry: a cube of outer edge a = 1 cm, sphero-radius r = 0.5 mm, core
// half-edge h = a/2 - r. Each contact is placed at core distance 2 r - delta
// (delta = 10 um) along +z, so the force on the upper grain is Kn delta z
// (Kn the pair's stiffness in series, Kn_grain / 2), acting at the middle of
// the overlap; torques are (point - centre) x force.
#include "polyhedra_helpers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace talus::test {
namespace {

constexpr double kEdge = 0.01, kR = 0.0005, kHalf = kEdge / 2 - kR;
constexpr double kDelta = 1e-5;
constexpr double kGrainStiffness = 1e4;
constexpr double kPairStiffness = kGrainStiffness / 2;

Material elastic() { return make_material(kGrainStiffness, 0, 1, 0); }

SimulationSettings settings() {
  SimulationSettings s;
  s.time_step = 1e-7;
  return s;
}

struct Expected {
  Eigen::Vector3d point;  // contact point
  Eigen::Vector3d force;  // on grain `upper`
  int upper, lower;
};

void expect_near(const Eigen::Vector3d& got, const Eigen::Vector3d& want, double tol, const char* what) {
  EXPECT_NEAR((got - want).norm(), 0.0, tol) << what << ": got (" << got.transpose() << "), want (" << want.transpose()
                                             << ")";
}

// Builds the step and checks forces and torques on both grains: the sums
// over the expected contacts (all between the same two grains, each of
// overlap kDelta). rel: relative tolerance (round-off, or the geometry's own
// small departure).
void check_contacts(const SceneDescription& scene, const std::vector<Expected>& contacts, double rel = 1e-9) {
  auto engine = make_step_engine(scene, settings()).engine;
  const HostState h = host_state(*engine);
  const int upper = contacts.front().upper, lower = contacts.front().lower;
  Eigen::Vector3d force = Eigen::Vector3d::Zero(), torque_upper = force, torque_lower = force;
  for (const Expected& e : contacts) {
    force += e.force;
    torque_upper += (e.point - centre_of(scene, upper)).cross(e.force);
    torque_lower += (e.point - centre_of(scene, lower)).cross(-e.force);
  }
  const double f_tol = rel * force.norm(), t_tol = rel * force.norm() * kEdge;
  expect_near(h.force[upper], force, f_tol, "force on the upper grain");
  expect_near(h.force[lower], -force, f_tol, "force on the lower grain");
  expect_near(h.torque[upper], torque_upper, t_tol, "torque on the upper grain");
  expect_near(h.torque[lower], torque_lower, t_tol, "torque on the lower grain");
  // One touching grain pair; overlaps within round-off, or within the
  // geometry's departure, which is second order in it (1e-2 rel covers it).
  const EnergyReport r = engine->energy();
  const double n = static_cast<double>(contacts.size());
  EXPECT_EQ(r.pair_contacts, 1);
  EXPECT_NEAR(r.max_overlap, kDelta, std::max(1e-9, 1e-2 * rel) * kDelta);
  EXPECT_NEAR(r.elastic, n * 0.5 * kPairStiffness * kDelta * kDelta, std::max(1e-8, 1e-2 * rel) * r.elastic);
}

void check_contact(const SceneDescription& scene, const Expected& e, double rel = 1e-9) {
  check_contacts(scene, {e}, rel);
}

// Lowest world vertex of a grain.
Eigen::Vector3d lowest_vertex(const SceneDescription& scene, int grain) {
  Eigen::Vector3d low = world_vertices(scene, grain).front();
  for (const auto& v : world_vertices(scene, grain))
    if (v.z() < low.z()) low = v;
  return low;
}

// A cube standing on a corner: body diagonal vertical, then tilted by 0.05 rad
// about x so that the corner is not below the centre (non-zero torques).
Eigen::Quaterniond corner_down() {
  return Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX())) *
         Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(0, 0, -1));
}

// Vertex of the corner-down cube on the top face of an axis-aligned cube.
// corner_first: the corner cube is grain 0, so the contact is V–F (else F–V).
void vertex_face_case(bool corner_first) {
  SceneDescription scene = open_scene();
  scene.materials = {elastic()};
  int flat = -1, corner = -1;
  if (corner_first) {
    corner = add_cube(scene, kEdge, kR, {0, 0, 0.03}, corner_down());
    flat = add_cube(scene, kEdge, kR, {0, 0, 0});
  } else {
    flat = add_cube(scene, kEdge, kR, {0, 0, 0});
    corner = add_cube(scene, kEdge, kR, {0, 0, 0.03}, corner_down());
  }
  // Move the corner to (0.5, 0.3, h + 2r - delta) mm over the top face z = h.
  const Eigen::Vector3d target(0.0005, 0.0003, kHalf + 2 * kR - kDelta);
  translate(scene, corner, target - lowest_vertex(scene, corner));
  Expected e;
  e.upper = corner;
  e.lower = flat;
  e.force = Eigen::Vector3d(0, 0, kPairStiffness * kDelta);
  e.point = Eigen::Vector3d(target.x(), target.y(), kHalf + kR - kDelta / 2);
  check_contact(scene, e);
}

TEST(PlacedContacts, VertexFace) { vertex_face_case(true); }
TEST(PlacedContacts, FaceVertex) { vertex_face_case(false); }

// Crossing edges: the lower cube turned 45 degrees about x (top edge along x
// at z = h sqrt 2), the upper one 45 degrees about y (bottom edge along y),
// offset so the crossing is at (1, 0) mm and the upper centre at y = 1.5 mm.
TEST(PlacedContacts, CrossingEdges) {
  SceneDescription scene = open_scene();
  scene.materials = {elastic()};
  const double s2 = std::sqrt(2.0);
  const int lower = add_cube(scene, kEdge, kR, {0, 0, 0},
                             Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitX())));
  const int upper = add_cube(scene, kEdge, kR, {0.001, 0.0015, 2 * kHalf * s2 + 2 * kR - kDelta},
                             Eigen::Quaterniond(Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitY())));
  Expected e;
  e.upper = upper;
  e.lower = lower;
  e.force = Eigen::Vector3d(0, 0, kPairStiffness * kDelta);
  e.point = Eigen::Vector3d(0.001, 0, kHalf * s2 + kR - kDelta / 2);
  check_contact(scene, e);
}

// Parallel edges: both cubes turned 45 degrees about x, the upper one shifted
// by 3 mm along the edges. The edges overlap over [3 - 4.5, 4.5] mm; the
// contacts are the two ends of the overlap (the upper edge's vertex at
// x = -1.5 mm, E–V, and the lower edge's vertex at x = 4.5 mm, V–E), as for
// an edge lying on a face. A twist about z (through the upper centre) of
// 1e-9 rad (nearly parallel, within kParallelSine) or of 1e-5 rad (beyond it:
// not parallel, but the crossing rule does not hold yet) gives the same two
// contacts, up to the O(twist) turn of the normals at the ends (lateral shift
// 4.5 mm * twist over the core distance 1 mm: 4.5e-5 at 1e-5 rad).
void parallel_edges_case(double twist, double rel) {
  SceneDescription scene = open_scene();
  scene.materials = {elastic()};
  const double s2 = std::sqrt(2.0), shift = 0.003;
  const Eigen::Quaterniond edge_up(Eigen::AngleAxisd(kPi / 4, Eigen::Vector3d::UnitX()));
  const int lower = add_cube(scene, kEdge, kR, {0, 0, 0}, edge_up);
  const int upper = add_cube(scene, kEdge, kR, {shift, 0, 2 * kHalf * s2 + 2 * kR - kDelta},
                             Eigen::Quaterniond(Eigen::AngleAxisd(twist, Eigen::Vector3d::UnitZ())) * edge_up);
  std::vector<Expected> ends;
  for (const double x : {shift - kHalf, kHalf}) {
    Expected e;
    e.upper = upper;
    e.lower = lower;
    e.force = Eigen::Vector3d(0, 0, kPairStiffness * kDelta);
    e.point = Eigen::Vector3d(x, 0, kHalf * s2 + kR - kDelta / 2);
    ends.push_back(e);
  }
  check_contacts(scene, ends, rel);
}

TEST(PlacedContacts, ParallelEdges) { parallel_edges_case(0, 1e-9); }
TEST(PlacedContacts, NearlyParallelEdges) { parallel_edges_case(1e-9, 1e-7); }
TEST(PlacedContacts, EdgesTwistedBeyondTheParallelTolerance) { parallel_edges_case(1e-5, 1e-4); }

// Two spheres (point cores): V–V along the centre line.
TEST(PlacedContacts, VertexVertexSpheres) {
  SceneDescription scene = open_scene();
  scene.materials = {elastic()};
  const double R = 0.002;
  const Eigen::Vector3d dir = Eigen::Vector3d(1, 2, 2).normalized();
  add_grain(scene, core::make_sphere_shape(R), kDensity, 0, {0, 0, 0});
  const Eigen::Vector3d c1 = (2 * R - kDelta) * dir;
  add_grain(scene, core::make_sphere_shape(R), kDensity, 0, {c1.x(), c1.y(), c1.z()});
  // A cube far away puts the scene on the sphero-polyhedral step (spheres
  // as point cores); alone, two spheres would take the sphere family.
  add_cube(scene, kEdge, kR, {0.05, 0.05, 0.05});
  Expected e;
  e.upper = 1;
  e.lower = 0;
  e.force = kPairStiffness * kDelta * dir;
  e.point = (R - kDelta / 2) * dir;
  check_contact(scene, e);
}

// Corner-down cube on the base plane z = 0: one vertex–plane contact.
TEST(PlacedContacts, VertexPlane) {
  SceneDescription scene = open_scene();
  scene.materials = {elastic()};
  scene.walls = {base_wall(elastic())};
  const int cube = add_cube(scene, kEdge, kR, {0, 0, 0.03}, corner_down());
  const Eigen::Vector3d target(0.002, -0.001, kR - kDelta);
  translate(scene, cube, target - lowest_vertex(scene, cube));
  auto engine = make_step_engine(scene, settings()).engine;
  const HostState h = host_state(*engine);
  const Eigen::Vector3d force(0, 0, kPairStiffness * kDelta);  // wall and grain in series
  const Eigen::Vector3d point(target.x(), target.y(), -kDelta / 2);
  expect_near(h.force[0], force, 1e-9 * force.norm(), "force on the cube");
  expect_near(h.torque[0], (point - centre_of(scene, cube)).cross(force), 1e-9 * force.norm() * kEdge,
              "torque on the cube");
  const EnergyReport r = engine->energy();
  EXPECT_EQ(r.wall_contacts, 1);
  EXPECT_NEAR(r.max_overlap, kDelta, 1e-9 * kDelta);
  EXPECT_NEAR(r.elastic, 0.5 * kPairStiffness * kDelta * kDelta, 1e-8 * r.elastic);
}

// Bad set-ups fail with a message, not a crash.
TEST(PlacedContacts, RejectsBadInput) {
  SceneDescription scene = open_scene();
  scene.materials = {elastic()};
  add_cube(scene, kEdge, kR, {0, 0, 0});
  SimulationSettings s = settings();
  s.time_step = -1;
  EXPECT_THROW(make_step_engine(scene, s), std::invalid_argument);
  s.time_step = 1;  // far above the stability limit
  EXPECT_THROW(make_step_engine(scene, s), std::invalid_argument);
  scene.grains[0].shape_id = 5;
  EXPECT_THROW(make_step_engine(scene, settings()), std::invalid_argument);
}

}  // namespace
}  // namespace talus::test
