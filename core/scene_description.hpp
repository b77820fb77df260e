#pragma once
// One description of a scene for every shape family, as the engine takes it:
// shapes in their body frames (origin at the centre of mass, principal
// axes; a sphere is a single-vertex core whose sphero-radius is its radius),
// grains that index them, materials, walls, gravity, the domain and the
// skin. validate_scene() is the one check of it; the Simulation runs it once.
#include "core/shape.hpp"
#include "core/voronoi_packing.hpp"

#include <kernels/materials.hpp>

#include <array>
#include <vector>

namespace talus {

using Array3 = std::array<double, 3>;

struct GrainDescription {
  int shape_id = 0;  // index into SceneDescription::shapes
  Array3 position{0, 0, 0};                       // centre of mass, world
  std::array<double, 4> orientation{1, 0, 0, 0};  // unit quaternion w, x, y, z: body -> world
  Array3 velocity{0, 0, 0};
  Array3 angular_velocity{0, 0, 0};  // WORLD frame (the device keeps it in the body frame)
  double mass = 0;
  Array3 principal_inertia{0, 0, 0};  // body frame (the shape's axes)
  int material_id = 0;
};

enum class WallKind { Plane, Cylinder, Mesh };

// One segment of a wall's schedule: from start to stop (s) at velocity and
// angular_velocity.
struct WallSegmentDescription {
  double start = 0;
  double stop = 0;
  Array3 velocity{0, 0, 0};
  Array3 angular_velocity{0, 0, 0};
};

// A rigid wall (kernels/rigid_wall.hpp) and its prescribed motion
// (kernels/wall_motion.hpp): still before motion_start and from motion_stop
// on, between them at velocity and angular_velocity about pivot; or, where
// schedule is not empty, its segments in turn, pivot being the axis point at
// the first one's start (it travels with the wall).
struct WallDescription {
  WallKind kind = WallKind::Plane;
  Array3 point{0, 0, 0};
  Array3 normal{0, 0, 1};  // plane: to the grains' side; cylinder: the axis; normalised on input
  double radius = 0;       // cylinder
  double length = 0;       // cylinder; 0: infinite
  bool inside = true;      // cylinder: grains inside it
  // Mesh (kernels/mesh_wall.hpp): world-frame vertices at t = 0, triangles
  // by vertex index, the triangles' sphero-radius; `point` is the reference
  // point of its load's torque and of its turn (kernels/mesh_wall.hpp,
  // MeshFrame).
  std::vector<Array3> mesh_vertices;
  std::vector<std::array<int, 3>> mesh_triangles;
  double sphero_radius = 0;
  Array3 velocity{0, 0, 0};
  Array3 angular_velocity{0, 0, 0};
  Array3 pivot{0, 0, 0};
  double motion_start = 0;
  double motion_stop = 0;  // <= motion_start: moves to the end of the run
  std::vector<WallSegmentDescription> schedule;  // in time order, not overlapping

  // The motion as segments: the schedule, or the one motion (its stop
  // infinite where it moves to the end), or none.
  std::vector<WallSegmentDescription> motion_segments() const;
  Material material;

  bool moves() const;
};

struct SceneDescription {
  std::vector<core::Shape> shapes;
  std::vector<GrainDescription> grains;
  std::vector<Material> materials;  // indexed by GrainDescription::material_id
  std::vector<WallDescription> walls;
  Array3 gravity{0, 0, -9.81};
  Array3 domain_lo{0, 0, 0};  // every grain centre must stay inside the domain
  Array3 domain_hi{0, 0, 0};
  // Axes (x, y, z) along which the domain repeats with period hi - lo
  // (docs/periodic_boundaries.md).
  std::array<bool, 3> periodic{false, false, false};
  double skin = 0;  // pair list skin and feature listing margin, m; 0: core::default_skin
};

// A solid sphere of uniform density (m = 4/3 pi r^3 rho, I = 2/5 m r^2).
// Consecutive spheres of one radius share a shape. Returns the grain index.
int add_sphere(SceneDescription& scene, const Array3& centre, double radius, double density, int material_id = 0,
               const Array3& velocity = {0, 0, 0}, const Array3& angular_velocity = {0, 0, 0});

// A grain of `shape` (given in any frame) of uniform `density`: the shape is
// moved to its body frame, and placed so that a point x of the shape's own
// coordinates lands at position + R(orientation) x. Returns the grain index.
int add_grain(SceneDescription& scene, const core::Shape& shape, double density, int material_id = 0,
              const Array3& position = {0, 0, 0}, const std::array<double, 4>& orientation = {1, 0, 0, 0});

// Every grain of a Voronoi packing (each its own shape) at its pose.
void add_voronoi_packing(SceneDescription& scene, const core::Packing& packing, double density, int material_id = 0);

// Throws std::invalid_argument saying what is wrong and where.
void validate_scene(const SceneDescription& scene);

// The lightest grain's mass (the scene has grains).
double lightest_mass(const SceneDescription& scene);

}  // namespace talus
