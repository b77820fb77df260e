// Triangle-mesh walls (docs/mesh_walls.md) against the analytic plane and
// against theory: a sphere and a cube on a square of two triangles follow the
// plane's trajectory (one contact where the diagonal is, not two) and rest
// with their weight on it; a sphere rolls across the diagonal and over a
// convex ridge without a force jump; a resumed run is bitwise the
// uninterrupted one; a mesh of many triangles gives the two-triangle result.
#include "tests/polyhedra/polyhedra_helpers.hpp"

#include <kernels/mesh_wall.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace talus::test {
namespace {

constexpr double kG = 9.81;
constexpr double kMeshRadius = 1e-5;  // the triangles' sphero-radius, m
constexpr double kStiffness = 1e4;    // of grain and wall: a grain-wall contact is the two in series
constexpr double kContact = 0.5 * kStiffness;

// The square [-L, L]^2 at height z0 as two triangles whose shared edge is the
// diagonal x = y: its surface (the cores dilated by kMeshRadius) is the
// plane z = z0 + kMeshRadius.
WallDescription two_triangles(const Material& m, double L, double z0 = 0) {
  WallDescription w;
  w.kind = WallKind::Mesh;
  w.mesh_vertices = {{-L, -L, z0}, {L, -L, z0}, {L, L, z0}, {-L, L, z0}};
  w.mesh_triangles = {{0, 1, 2}, {0, 2, 3}};
  w.sphero_radius = kMeshRadius;
  w.material = m;
  return w;
}

// The same square as an n x n grid of cells, two triangles each, diagonals
// alternating (vertices shared by 4 or 8 triangles).
WallDescription grid_of_triangles(const Material& m, double L, int n) {
  WallDescription w;
  w.kind = WallKind::Mesh;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) w.mesh_vertices.push_back({-L + 2 * L * i / n, -L + 2 * L * j / n, 0});
  const auto at = [n](int i, int j) { return i + (n + 1) * j; };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      if ((i + j) % 2 == 0) {
        w.mesh_triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
        w.mesh_triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
      } else {
        w.mesh_triangles.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
        w.mesh_triangles.push_back({at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
      }
    }
  w.sphero_radius = kMeshRadius;
  w.material = m;
  return w;
}

struct Trace {
  std::vector<Eigen::Vector3d> position, force;  // grain 0, every step
  Eigen::Vector3d wall_force{0, 0, 0};           // at the last step
  EnergyReport energy;                           // at the last step
};

Trace run(const SceneDescription& scene, long steps) {
  SimulationSettings settings;
  settings.record_wall_loads = true;
  auto built = make_step_engine(scene, settings);
  Trace t;
  for (long k = 0; k < steps; ++k) {
    built.engine->advance(1);
    const HostState s = host_state(*built.engine);
    t.position.push_back(s.position[0]);
    t.force.push_back(s.force[0]);
  }
  const std::vector<WallLoad> loads = built.engine->wall_loads();
  t.wall_force = {loads[0].force.x, loads[0].force.y, loads[0].force.z};
  t.energy = built.engine->energy();
  return t;
}

// The energy report of a grain at rest on the mesh is the plane's: elastic
// energy and largest overlap to rounding, one touching grain-wall pair.
void expect_same_report(const EnergyReport& mesh, const EnergyReport& plane) {
  EXPECT_GT(plane.elastic, 0.0);
  EXPECT_NEAR(mesh.elastic, plane.elastic, 1e-9 * plane.elastic);
  EXPECT_NEAR(mesh.max_overlap, plane.max_overlap, 1e-12);
  EXPECT_EQ(mesh.wall_contacts, 1);
  EXPECT_EQ(plane.wall_contacts, 1);
}

double largest_gap(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  double gap = 0;
  for (std::size_t k = 0; k < a.size(); ++k) gap = std::max(gap, (a[k] - b[k]).norm());
  return gap;
}

// A sphere (r 5 mm) dropped from 0.2 mm above the surface with damping (e =
// 0.3) settles in about 0.1 s. Over the two triangles it must follow the
// plane z = kMeshRadius step for step: the two geometries differ only in
// rounding (the closest point of a triangle against a plane's height), so
// the trajectories agree to 1e-12 m, and a double contact on the diagonal
// (twice the stiffness) would put them micrometres apart. At rest the force
// on the mesh is the weight (1e-6, the damped oscillation's remainder), and
// the energy report is the plane's.
// Places: inside one triangle, on the diagonal, and at (L/2, L/2) on it.
TEST(MeshWall, ASphereOnTwoTrianglesFollowsThePlaneAndRestsWithItsWeight) {
  const double radius = 0.005, L = 0.05;
  const Material m = make_material(kStiffness, 5e3, 0.3, 0.4);
  const Array3 places[] = {{0.013, -0.021, 0}, {0.01, 0.01, 0}, {0.5 * L, 0.5 * L, 0}};
  for (const Array3& at : places) {
    SceneDescription mesh = open_scene({0, 0, -kG}, 0.1), plane = mesh;
    mesh.materials = plane.materials = {m};
    mesh.walls = {two_triangles(m, L)};
    plane.walls = {base_wall(m, kMeshRadius)};
    const Array3 centre{at[0], at[1], kMeshRadius + radius + 2e-4};
    add_sphere(mesh, centre, radius, kDensity);
    add_sphere(plane, centre, radius, kDensity);
    const long steps = 4000;
    const Trace a = run(mesh, steps), b = run(plane, steps);
    EXPECT_LT(largest_gap(a.position, b.position), 1e-12) << at[0] << ", " << at[1];
    EXPECT_LT(largest_gap(a.force, b.force), 1e-9 * mesh.grains[0].mass * kG) << at[0] << ", " << at[1];
    const Eigen::Vector3d weight(0, 0, -mesh.grains[0].mass * kG);
    EXPECT_LT((a.wall_force - weight).norm(), 1e-6 * weight.norm()) << a.wall_force.transpose();
    expect_same_report(a.energy, b.energy);
    // It did land: the overlap at rest is m g / (kn / 2).
    EXPECT_NEAR(a.position.back().z(), kMeshRadius + radius - mesh.grains[0].mass * kG / kContact, 1e-9);
  }
}

// A rounded cube (6 mm, r 0.5 mm) dropped onto the two triangles, axis
// aligned with two of its bottom core corners exactly on the diagonal, and
// turned 30 degrees about z so that two of its bottom edges cross the
// diagonal: the same trajectory as on the plane (a contact of a corner on
// the diagonal counted twice, or an edge–edge contact with the flat
// diagonal, would change the stiffness), and at rest its weight on the mesh.
TEST(MeshWall, ACubeOnTwoTrianglesFollowsThePlaneAndRestsWithItsWeight) {
  const double edge = 0.006, r = 0.0005, L = 0.05;
  const Material m = make_material(kStiffness, 5e3, 0.3, 0.4);
  const Eigen::Quaterniond turns[] = {Eigen::Quaterniond::Identity(),
                                      Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()))};
  for (const Eigen::Quaterniond& q : turns) {
    SceneDescription mesh = open_scene({0, 0, -kG}, 0.1), plane = mesh;
    mesh.materials = plane.materials = {m};
    mesh.walls = {two_triangles(m, L)};
    plane.walls = {base_wall(m, kMeshRadius)};
    const Eigen::Vector3d centre(0, 0, kMeshRadius + 0.5 * edge + 2e-4);
    add_cube(mesh, edge, r, centre, q);
    add_cube(plane, edge, r, centre, q);
    const long steps = 4000;
    const Trace a = run(mesh, steps), b = run(plane, steps);
    const double weight_norm = mesh.grains[0].mass * kG;
    EXPECT_LT(largest_gap(a.position, b.position), 1e-12) << q.coeffs().transpose();
    EXPECT_LT(largest_gap(a.force, b.force), 1e-9 * weight_norm) << q.coeffs().transpose();
    const Eigen::Vector3d weight(0, 0, -weight_norm);
    EXPECT_LT((a.wall_force - weight).norm(), 1e-6 * weight_norm) << a.wall_force.transpose();
    expect_same_report(a.energy, b.energy);
    // Four corners share the weight: overlap m g / (4 kn / 2).
    EXPECT_NEAR(a.position.back().z(), kMeshRadius + 0.5 * edge - weight_norm / (4 * kContact), 1e-9);
  }
}

// The same cube and sphere on a 16 x 16 grid of triangles (vertices shared
// by up to 8 triangles, the cube's face over interior vertices and
// diagonals, which are flat and take no face–vertex or edge–edge contact):
// the plane's trajectory again.
TEST(MeshWall, AGridOfTrianglesActsAsThePlane) {
  const Material m = make_material(kStiffness, 5e3, 0.3, 0.4);
  for (int sphere = 0; sphere < 2; ++sphere) {
    SceneDescription mesh = open_scene({0, 0, -kG}, 0.1), plane = mesh;
    mesh.materials = plane.materials = {m};
    mesh.walls = {grid_of_triangles(m, 0.02, 16)};
    plane.walls = {base_wall(m, kMeshRadius)};
    if (sphere) {
      add_sphere(mesh, {0.0025, 0.0025, kMeshRadius + 0.005 + 2e-4}, 0.005, kDensity);  // over a vertex
      add_sphere(plane, {0.0025, 0.0025, kMeshRadius + 0.005 + 2e-4}, 0.005, kDensity);
    } else {
      const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
      add_cube(mesh, 0.006, 0.0005, {0.001, 0.0007, kMeshRadius + 0.003 + 2e-4}, q);
      add_cube(plane, 0.006, 0.0005, {0.001, 0.0007, kMeshRadius + 0.003 + 2e-4}, q);
    }
    const Trace a = run(mesh, 3000), b = run(plane, 3000);
    EXPECT_LT(largest_gap(a.position, b.position), 1e-12) << (sphere ? "sphere" : "cube");
  }
}

// A cube (6 mm, r 0.5 mm, core face [-1.5, 3.5] mm square about its centre
// at (1, 1) mm) overhanging the corner of a mesh square [0, 5 cm]^2: one
// core corner is over the mesh (vertex–face); two bottom core edges cross
// the mesh's boundary edges (edge–edge) and the mesh's corner is under the
// core face (face–vertex). The four make the support square [0, 3.5] mm^2,
// which holds the centre's projection (1, 1) mm: the cube rests, tilted by
// no more than the springs' give (overlaps ~ 1e-6 m over 3.5 mm: < 1e-3
// rad), its weight on the mesh. With the corner's contact alone it would
// tip over the mesh's edge.
TEST(MeshWall, ACubeOverhangingTheMeshCornerRestsOnItsEdgesAndCorner) {
  const double edge = 0.006, r = 0.0005, L = 0.05;
  const Material m = make_material(kStiffness, 5e3, 0.3, 0.4);
  SceneDescription scene = open_scene({0, 0, -kG}, 0.1);
  scene.materials = {m};
  WallDescription w = two_triangles(m, L);
  w.mesh_vertices = {{0, 0, 0}, {L, 0, 0}, {L, L, 0}, {0, L, 0}};
  scene.walls = {w};
  add_cube(scene, edge, r, {0.001, 0.001, kMeshRadius + 0.5 * edge + 2e-4});
  const Trace a = run(scene, 8000);
  SimulationSettings settings;
  const HostState s = [&] {
    auto built = make_step_engine(scene, settings);
    built.engine->advance(8000);
    return host_state(*built.engine);
  }();
  // The turn from the start (the grain's body frame is its principal axes, not the scene's).
  const auto& q0 = scene.grains[0].orientation;
  const Eigen::Quaterniond start(q0[0], q0[1], q0[2], q0[3]);
  const double tilt = 2 * std::acos(std::min(1.0, std::fabs(start.dot(s.orientation[0]))));
  EXPECT_LT(tilt, 1e-3);
  EXPECT_NEAR(s.position[0].z(), kMeshRadius + 0.5 * edge, 2e-6);  // overlaps ~ m g / kn
  EXPECT_LT(s.velocity[0].norm(), 1e-4);
  const double weight = scene.grains[0].mass * kG;
  EXPECT_LT((a.wall_force - Eigen::Vector3d(0, 0, -weight)).norm(), 1e-4 * weight) << a.wall_force.transpose();
  EXPECT_EQ(a.energy.wall_contacts, 1);
}

// A sphere rolling (v = 0.05 m/s, spin v / r) across the flat diagonal: the
// force on it is the plane's at every step, to 1e-9 m g (a double or a lost
// contact at the crossing would be a jump of m g), and the contact's spring
// is handed over from one triangle to the next.
TEST(MeshWall, ASphereRollsAcrossTheDiagonalWithThePlanesForce) {
  const double radius = 0.005, v = 0.05;
  const Material m = make_material(kStiffness, 5e3, 0.3, 0.4);
  SceneDescription mesh = open_scene({0, 0, -kG}, 0.1), plane = mesh;
  mesh.materials = plane.materials = {m};
  mesh.walls = {two_triangles(m, 0.05)};
  plane.walls = {base_wall(m, kMeshRadius)};
  const double mass = 4.0 / 3.0 * M_PI * radius * radius * radius * kDensity;
  const Array3 centre{-0.01, 0.0, kMeshRadius + radius - mass * kG / kContact};
  add_sphere(mesh, centre, radius, kDensity, 0, {v, 0, 0}, {0, v / radius, 0});
  add_sphere(plane, centre, radius, kDensity, 0, {v, 0, 0}, {0, v / radius, 0});
  SimulationSettings settings;
  auto built = make_step_engine(mesh, settings);
  const long steps = static_cast<long>(0.4 / built.time_step);  // 2 cm: across x = y = 0
  const Trace a = run(mesh, steps), b = run(plane, steps);
  ASSERT_GT(a.position.back().x(), 0.005);
  EXPECT_LT(largest_gap(a.force, b.force), 1e-9 * mass * kG);
  EXPECT_LT(largest_gap(a.position, b.position), 1e-12);
}

// A sphere rolling over a convex ridge: two triangles strips meeting along
// the y axis, each falling away at 2 degrees. Crossing the ridge the contact
// goes face – edge – face; the normal force's direction turns by 4 degrees
// over the edge's arc and its size dips by the centripetal v^2 / (r + r_t)
// = 5 % of m g, spread over the arc (about 3.5 ms, 80 steps): the bound on
// the change of the force between two steps within 2 mm of the ridge is 1 %
// of m g (a lost or double contact would be a change of m g).
TEST(MeshWall, ASphereRollsOverARidgeWithoutAForceJump) {
  const double radius = 0.005, slope = 2.0 * M_PI / 180, L = 0.05;
  const Material m = make_material(kStiffness, 5e3, 0.3, 0.4);
  SceneDescription scene = open_scene({0, 0, -kG}, 0.1);
  scene.materials = {m};
  WallDescription w;
  w.kind = WallKind::Mesh;
  const double drop = L * std::tan(slope);
  w.mesh_vertices = {{0, -L, 0}, {0, L, 0}, {L, L, -drop}, {L, -L, -drop}, {-L, L, -drop}, {-L, -L, -drop}};
  w.mesh_triangles = {{0, 3, 2}, {0, 2, 1}, {0, 1, 4}, {0, 4, 5}};
  w.sphero_radius = kMeshRadius;
  w.material = m;
  scene.walls = {w};
  const double mass = 4.0 / 3.0 * M_PI * radius * radius * radius * kDensity;
  // On the left slope, 5 mm from the ridge, rolling up towards it.
  const double x0 = -0.005, rest = kMeshRadius + radius - mass * kG * std::cos(slope) / kContact;
  const Eigen::Vector3d normal(-std::sin(slope), 0, std::cos(slope));
  const Eigen::Vector3d on_slope(x0, 0, x0 * std::tan(slope));
  const Eigen::Vector3d c = on_slope + rest * normal;
  const double speed = 0.08;  // up the slope, loses about 0.4 of v^2 to the rise
  add_sphere(scene, {c.x(), c.y(), c.z()}, radius, kDensity, 0,
             {speed * std::cos(slope), 0, speed * std::sin(slope)}, {0, speed / radius, 0});
  SimulationSettings settings;
  auto built = make_step_engine(scene, settings);
  const long steps = static_cast<long>(0.25 / built.time_step);
  const Trace a = run(scene, steps);
  ASSERT_GT(a.position.back().x(), 0.004) << "the sphere did not cross the ridge";
  double jump = 0;
  std::size_t where = 0;
  for (std::size_t k = 1; k < a.force.size(); ++k)
    if (std::fabs(a.position[k].x()) < 0.002 && (a.force[k] - a.force[k - 1]).norm() > jump) {
      jump = (a.force[k] - a.force[k - 1]).norm();
      where = k;
    }
  if (std::getenv("MESH_DEBUG"))
    for (std::size_t k = where > 30 ? where - 30 : 0; k < std::min(a.force.size(), where + 30); ++k)
      std::printf("%zu x %.6e z %.6e f %.6e %.6e %.6e\n", k, a.position[k].x(), a.position[k].z(), a.force[k].x(),
                  a.force[k].y(), a.force[k].z());
  EXPECT_LT(jump, 0.01 * mass * kG);
}

// A run with a frictional sphere and cube on a mesh, stopped and resumed from
// its exported state (the mesh contacts' springs by grain), is bitwise the
// uninterrupted run.
TEST(MeshWall, AResumedRunIsBitwiseTheUninterruptedOne) {
  auto scene_of = [] {
    SceneDescription scene = open_scene({0, 0, -kG}, 0.1);
    const Material m = make_material(kStiffness, 5e3, 0.3, 0.5);
    scene.materials = {m};
    scene.walls = {grid_of_triangles(m, 0.03, 6)};
    add_sphere(scene, {0.0, 0.0, 0.0052}, 0.005, kDensity, 0, {0.05, 0.02, 0}, {0, 0, 0});
    // Tilted: it lands on a corner and tips onto a face (its lowest point starts 0.4 mm up).
    add_cube(scene, 0.006, 0.0005, {0.012, 0.01, 0.0046},
             Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 1, 0).normalized())));
    return scene;
  };
  const auto [a, b] = straight_and_resumed(scene_of, SimulationSettings{}, 1300, 1700);
  for (std::size_t i = 0; i < a.position.size(); ++i) {
    EXPECT_EQ(a.position[i], b.position[i]) << i;
    EXPECT_EQ(a.velocity[i], b.velocity[i]) << i;
  }
  // And the mesh did act: the sphere slid and rolled, not fell.
  EXPECT_GT(a.position[0].z(), 0.004);
  EXPECT_GT(std::fabs(a.position[0].x()), 0.001);
}

// A vertical square of two triangles in the plane x = x0, spanning y and z
// in [-L, L] (its surface, for a grain at x > x0, is x = x0 + kMeshRadius).
// A rounded cube turned 45 degrees about y, its lower edge (along y) across
// the apex of a low mesh pyramid (base 6 x 6 cm, 5 mm high): the apex is a
// mesh vertex in the region of the cube's edge, outside both of its faces,
// and only the edge-vertex contact holds the cube (without it the apex would
// sink into the core until a face took it, some 0.3 mm deeper). Dropped from
// 0.1 mm, the cube comes to rest balanced on the one contact: its centre at
// the touching height less m g / k, the load on the mesh its weight.
TEST(MeshWall, ACubeRestsWithAnEdgeOnAMeshSpike) {
  const double edge = 0.006, r = 0.0005, L = 0.03, h = 0.005;
  const Material m = make_material(kStiffness, 5e3, 0.3, 0.4);
  SceneDescription scene = open_scene({0, 0, -kG}, 0.1);
  scene.materials = {m};
  WallDescription spike;
  spike.kind = WallKind::Mesh;
  spike.mesh_vertices = {{0, 0, 0}, {-L, -L, -h}, {L, -L, -h}, {L, L, -h}, {-L, L, -h}};
  spike.mesh_triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}};
  spike.sphero_radius = kMeshRadius;
  spike.material = m;
  scene.walls = {spike};
  const double depth = std::sqrt(2.0) * (0.5 * edge - r);  // the lower core edge below the centre
  const double touching = kMeshRadius + r + depth;
  add_cube(scene, edge, r, {0, 0, touching + 1e-4}, Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitY())));
  const Trace t = run(scene, 12000);
  const double weight = scene.grains[0].mass * kG, overlap = weight / kContact;
  EXPECT_NEAR(t.position.back().z(), touching - overlap, 0.02 * overlap);
  EXPECT_NEAR(t.wall_force.z(), -weight, 0.02 * weight);
  EXPECT_LT(std::abs(t.position.back().x()) + std::abs(t.position.back().y()), 1e-9);
  EXPECT_EQ(t.energy.wall_contacts, 1);
  EXPECT_NEAR(t.energy.max_overlap, overlap, 0.05 * overlap);
}

// The same grain, a sphere of `radius` or a rounded cube of `edge` and
// sphero-radius r, at `centre` in the mesh scene and in the plane scene,
// each run for `steps`: the mesh run must follow the plane run step for step
// (1e-11 m, forces to 1e-6 of the weight). Returns the mesh run.
Trace expect_mesh_follows_plane(SceneDescription mesh, SceneDescription plane, const bool cube, const double radius,
                                const double edge, const double r, const Array3& centre, const long steps,
                                const std::string& name) {
  for (SceneDescription* sc : {&mesh, &plane}) {
    if (cube)
      add_cube(*sc, edge, r, {centre[0], centre[1], centre[2]});
    else
      add_sphere(*sc, centre, radius, kDensity);
  }
  const Trace a = run(mesh, steps), b = run(plane, steps);
  EXPECT_LT(largest_gap(a.position, b.position), 1e-11) << name;
  EXPECT_LT(largest_gap(a.force, b.force), 1e-6 * mesh.grains[0].mass * kG) << name;
  return a;
}

WallDescription vertical_square(const Material& m, double x0, double L) {
  WallDescription w;
  w.kind = WallKind::Mesh;
  w.mesh_vertices = {{x0, -L, -L}, {x0, L, -L}, {x0, L, L}, {x0, -L, L}};
  w.mesh_triangles = {{0, 1, 2}, {0, 2, 3}};
  w.sphero_radius = kMeshRadius;
  w.point = {x0, 0, 0};
  w.pivot = w.point;
  w.material = m;
  return w;
}

// A translating mesh is touched where it is now, at its velocity: a sphere,
// and a rounded cube, resting on a still floor of two triangles and pushed
// along it by a mesh square moving at 5 cm/s (gap 0.5 mm at the start, 25 ms
// of pushing, with friction on the floor and on the pusher), step for step
// the run of the same scene made of planes (a still base plane and a moving
// plane); so is a floor lifted by a two-segment schedule. The meshes' and
// the planes' arithmetic differ in rounding only: 1e-11 m.
TEST(MeshWall, ATranslatingMeshActsAsTheMovingPlane) {
  const double radius = 0.005, edge = 0.006, r = 0.0005, L = 0.03, V = 0.05;
  const Material m = make_material(kStiffness, 5e3, 0.3, 0.4);
  for (const bool cube : {false, true}) {
    const double half = cube ? 0.5 * edge : radius;
    SceneDescription mesh = open_scene({0, 0, -kG}, 0.1), plane = mesh;
    mesh.materials = plane.materials = {m};
    const double x0 = -half - 5e-4 - kMeshRadius;
    WallDescription pusher = vertical_square(m, x0, L);
    pusher.velocity = {V, 0, 0};
    WallDescription pusher_plane = base_wall(m);
    pusher_plane.point = {x0 + kMeshRadius, 0, 0};
    pusher_plane.normal = {1, 0, 0};
    pusher_plane.pivot = pusher_plane.point;
    pusher_plane.velocity = {V, 0, 0};
    mesh.walls = {two_triangles(m, L), pusher};
    plane.walls = {base_wall(m, kMeshRadius), pusher_plane};
    const Array3 centre{0, 0, kMeshRadius + half + 1e-4};
    const Trace a = expect_mesh_follows_plane(mesh, plane, cube, radius, edge, r, centre, 2800, cube ? "cube" : "sphere");
    // And it was pushed: more than 1 mm along x by the end.
    EXPECT_GT(a.position.back().x(), 1e-3) << (cube ? "cube" : "sphere");
  }
  // The floor lifted: 2 cm/s for 20 ms, still 10 ms, 1 cm/s for 10 ms.
  SceneDescription mesh = open_scene({0, 0, -kG}, 0.1), plane = mesh;
  mesh.materials = plane.materials = {m};
  WallSegmentDescription first, second;
  first.stop = 0.02;
  first.velocity = {0, 0, 0.02};
  second.start = 0.03;
  second.stop = 0.04;
  second.velocity = {0, 0, 0.01};
  WallDescription floor = two_triangles(m, L), base = base_wall(m, kMeshRadius);
  floor.schedule = base.schedule = {first, second};
  mesh.walls = {floor};
  plane.walls = {base};
  add_sphere(mesh, {0.004, -0.002, kMeshRadius + radius}, radius, kDensity);
  add_sphere(plane, {0.004, -0.002, kMeshRadius + radius}, radius, kDensity);
  const Trace a = run(mesh, 4000), b = run(plane, 4000);
  EXPECT_LT(largest_gap(a.position, b.position), 1e-11);
  EXPECT_GT(a.position.back().z(), kMeshRadius + radius + 4e-4);  // lifted by 0.5 mm in all
}

// A turning mesh is touched where it stands now, at its material's velocity
// there: a sphere and a rounded cube on a floor of two triangles turning
// about the vertical axis (a turntable, 2 rad/s, the grains 8 mm off the
// axis), and on one tilting about the x axis (0.5 rad/s, the grains 1 cm off
// it), step for step the run of the same scene with the plane turning alike.
// The mesh's frame and the plane's arithmetic differ in rounding only.
TEST(MeshWall, ATurningMeshActsAsTheTurningPlane) {
  const double radius = 0.005, edge = 0.006, r = 0.0005, L = 0.03;
  const Material m = make_material(kStiffness, 5e3, 0.3, 0.4);
  for (const bool tilt : {false, true}) {
    for (const bool cube : {false, true}) {
      const std::string name = std::string(tilt ? "tilting " : "turntable ") + (cube ? "cube" : "sphere");
      const double half = cube ? 0.5 * edge : radius;
      SceneDescription mesh = open_scene({0, 0, -kG}, 0.1), plane = mesh;
      mesh.materials = plane.materials = {m};
      WallDescription floor = two_triangles(m, L), base = base_wall(m, kMeshRadius);
      floor.angular_velocity = base.angular_velocity = tilt ? Array3{0.5, 0, 0} : Array3{0, 0, 2};
      floor.pivot = base.pivot = {0, 0, 0};
      mesh.walls = {floor};
      plane.walls = {base};
      const Array3 centre{tilt ? 0.0 : 0.008, tilt ? 0.01 : 0.0, kMeshRadius + half + 1e-4};
      const Trace a = expect_mesh_follows_plane(mesh, plane, cube, radius, edge, r, centre, 2800, name);
      // And it moved with the floor: carried round (the turntable), lifted
      // as the floor under it rose (the tilt).
      if (tilt)
        EXPECT_GT(a.position.back().z(), centre[2] + 5e-5) << name;
      else
        EXPECT_GT(a.position.back().y(), 1e-4) << name;
    }
  }
}

// A run with a moving mesh (a translating one, a turning one) stopped and
// resumed from its exported state (the mesh's place comes from the step
// count it carries) is bitwise the uninterrupted run.
TEST(MeshWall, AResumedRunWithAMovingMeshIsBitwiseTheUninterruptedOne) {
  for (const bool turning : {false, true}) {
    auto scene_of = [turning] {
      SceneDescription scene = open_scene({0, 0, -kG}, 0.1);
      const Material m = make_material(kStiffness, 5e3, 0.3, 0.5);
      scene.materials = {m};
      WallDescription floor = grid_of_triangles(m, 0.03, 6);
      if (turning)
        floor.angular_velocity = {0, 0, 3};  // a turntable of triangles
      else
        floor.velocity = {0.04, 0.01, 0};  // a belt of triangles
      floor.motion_start = 0.005;
      scene.walls = {floor};
      add_sphere(scene, {0.0, 0.0, 0.0052}, 0.005, kDensity);
      add_cube(scene, 0.006, 0.0005, {0.012, 0.01, 0.0032});
      return scene;
    };
    const auto [a, b] = straight_and_resumed(scene_of, SimulationSettings{}, 1300, 1700);
    for (std::size_t i = 0; i < a.position.size(); ++i) {
      EXPECT_EQ(a.position[i], b.position[i]) << i << (turning ? " turning" : " translating");
      EXPECT_EQ(a.velocity[i], b.velocity[i]) << i << (turning ? " turning" : " translating");
    }
    // And the floor did drag them: along x (the belt); the cube round the
    // axis (the turntable), its y growing.
    if (turning) {
      EXPECT_GT(a.position[1].y(), 0.01 + 1e-4);
    } else {
      EXPECT_GT(a.position[0].x(), 1e-4);
      EXPECT_GT(a.position[1].x(), 0.012 + 1e-4);
    }
  }
}

// One device thread visits the triangles near the box [lo, hi], counting
// each visit (a free function: nvcc takes no device lambda in a TEST body).
void CountNearTriangleVisits(const MeshWalls& mesh, const Vec3 lo, const Vec3 hi, const DeviceView<int*>& visits) {
  Kokkos::parallel_for(
      "test::mesh::visit", Kokkos::RangePolicy<ExecSpace>(0, 1), KOKKOS_LAMBDA(const int) {
        for_each_near_triangle(mesh, lo, hi, [&](const int t) { visits(t) += 1; });
      });
}

// The grid of a mesh of 100352 triangles (a 10 cm square, 224 x 224 cells
// of two): a grain's box (radius 2 mm, reach 2 mm + r_t) visits every
// triangle near it exactly once, and few beyond them (the cells' rounding):
// its cost is its near triangles', not the mesh's. Near: the triangle's box,
// widened by r_t, meets the grain's box. 40 boxes across the square, some
// over its edges.
TEST(MeshWall, AGrainVisitsEachNearTriangleOnceAndFewOthers) {
  MeshWallInput in;
  in.sphero_radius = kMeshRadius;
  const int n = 224;
  const double L = 0.1;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) in.vertices.push_back({L * i / n, L * j / n, 0});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = i + (n + 1) * j;
      in.triangles.push_back({a, a + 1, a + n + 2});
      in.triangles.push_back({a, a + n + 2, a + n + 1});
    }
  const double reach = 0.002;
  const MeshWalls mesh = build_mesh_walls({in}, reach);
  const int nt = mesh.triangle_count;
  ASSERT_EQ(nt, 2 * n * n);
  DeviceView<int*> visits("visits", nt);
  for (int k = 0; k < 40; ++k) {
    const Vec3 centre{-0.002 + 0.104 * ((k * 37) % 40) / 40.0, -0.002 + 0.104 * ((k * 13) % 40) / 40.0, 0.001};
    const Real half = reach + kMeshRadius;
    const Vec3 lo = centre - Vec3{half, half, half}, hi = centre + Vec3{half, half, half};
    Kokkos::deep_copy(visits, 0);
    CountNearTriangleVisits(mesh, lo, hi, visits);
    auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), visits);
    int near = 0, visited = 0, twice = 0, missed = 0;
    for (int t = 0; t < nt; ++t) {
      const auto& tri = in.triangles[static_cast<std::size_t>(t)];
      Vec3 bl = in.vertices[tri[0]], bh = bl;
      for (int c = 1; c < 3; ++c) {
        const Vec3 p = in.vertices[tri[c]];
        bl = {std::min(bl.x, p.x), std::min(bl.y, p.y), std::min(bl.z, p.z)};
        bh = {std::max(bh.x, p.x), std::max(bh.y, p.y), std::max(bh.z, p.z)};
      }
      const double r = kMeshRadius;
      const bool is_near = bl.x - r <= hi.x && bh.x + r >= lo.x && bl.y - r <= hi.y && bh.y + r >= lo.y &&
                           bl.z - r <= hi.z && bh.z + r >= lo.z;
      near += is_near;
      visited += v(t) > 0;
      twice += v(t) > 1;
      missed += is_near && v(t) == 0;
    }
    EXPECT_EQ(twice, 0) << k;
    EXPECT_EQ(missed, 0) << k;
    EXPECT_GT(near, 0) << k;
    EXPECT_LE(visited, 2 * near + 200) << k << ": " << near << " near, " << visited << " visited";
    EXPECT_LT(visited, nt / 100) << k;
  }
}

}  // namespace
}  // namespace talus::test
