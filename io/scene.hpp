#pragma once
// The Scene: everything a run needs, as plain data, in SI units (m, kg, s).
// Filled by the scene parser (io/scene_parser.hpp) from a TOML file; every
// field here has exactly one key in io/scene_schema.cpp, which is also the
// source of io/scene_reference.md. After parse_scene() returns, every
// optional default has been made explicit, so a Scene is always "resolved".
#include <array>
#include <map>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace talus::io {

using Vector3 = std::array<double, 3>;
using Vector2 = std::array<double, 2>;
using Quaternion = std::array<double, 4>;  // w, x, y, z (unit)

enum class EndCondition { Duration, Rest };
// The grain mass the automatic time step is scaled by (docs/time_step.md).
enum class TimeStepMass { Lightest, Mean, Percentile };

struct SimulationSettings {
  // Time step: an explicit value (s) or none for "auto" (safety_factor * sqrt(m_min / Kn_max)).
  std::optional<double> dt;
  double safety_factor = 0.05;
  TimeStepMass dt_mass = TimeStepMass::Lightest;  // the m of the automatic dt
  double dt_mass_percentile = 5.0;                // with dt_mass = Percentile: that percentile of the grain masses
  EndCondition end = EndCondition::Duration;
  double duration = 0.0;                   // s; the end time when end == Duration
  double rest_kinetic_energy_ratio = 1e-6;  // rest when E_kin < ratio * peak E_kin (end == Rest)
  double max_duration = 10.0;               // s; a run until rest stops here at the latest
  std::int64_t seed = 1;
  // Pair list margin (m); none: the engine's default for the scene's shape
  // family, made explicit when the scene is built.
  std::optional<double> skin;
  // Candidate pair (and history) slots per grain; none: 8 for spheres, 16
  // with polyhedra, made explicit when the scene is built.
  std::optional<std::int64_t> pairs_per_grain;
  std::int64_t feature_pairs_per_grain = 1000;  // listed feature pair slots per grain (polyhedra)
  bool energy_bookkeeping = true;  // the step's dissipation records (the series' dissipated_* columns)
};

// Box that every grain centre must stay inside (the engine's cell grid covers
// it). None: from the initial grains, made explicit when the scene is built.
struct DomainSettings {
  std::optional<Vector3> lo;
  std::optional<Vector3> hi;
  std::vector<std::string> periodic;  // axes "x", "y", "z" that repeat with period hi - lo
};

// A contact material. How two materials combine into a pair: docs/contact_model.md (Materials).
struct Material {
  std::string name;
  double density = 0.0;               // kg/m^3
  double normal_stiffness = 0.0;      // N/m
  double tangential_stiffness = 0.0;  // N/m
  // Exactly one of the two damping forms is given in a scene.
  std::optional<double> restitution;    // coefficient of restitution e in (0, 1]
  std::optional<double> damping_ratio;  // zeta in [0, 1)
  double friction = 0.0;                // Coulomb coefficient mu
};

enum class WallType { Plane, Cylinder, Mesh };

// A rigid wall: an infinite plane (grains on the side the normal points to),
// a cylinder (grains inside it, or outside), or a triangle mesh (touched
// from either side, still; docs/mesh_walls.md), optionally moving: still
// until motion_start, then at velocity and angular_velocity about a pivot
// that travels with it, still again from motion_stop on (if given); or, with
// a schedule, through its segments in turn (still between and after them).
struct Wall {
  std::string name;
  WallType type = WallType::Plane;
  Vector3 point{0.0, 0.0, 0.0};   // plane: a point of it; cylinder: a point of the axis (a finite one's first end)
  Vector3 normal{0.0, 0.0, 1.0};  // plane; unit after parsing
  Vector3 axis{0.0, 0.0, 1.0};    // cylinder; unit after parsing
  double radius = 0.0;            // cylinder
  double length = 0.0;            // cylinder, from point along the axis; 0: infinite
  bool inside = true;             // cylinder: grains inside it
  // Mesh: the triangles as read (a file's, or given), placed by
  // point + R(orientation) (scale x vertex); `file` as written, relative to
  // the scene file ("" where vertices are given; the resolved scene states
  // vertices and triangles instead).
  std::string file;
  std::vector<Vector3> vertices;
  std::vector<Vector3> triangles;  // vertex indices (from 0), whole numbers
  double scale = 1.0;
  Quaternion orientation{1.0, 0.0, 0.0, 0.0};
  double sphero_radius = 0.0;  // m, of every triangle, not scaled
  Vector3 velocity{0.0, 0.0, 0.0};          // m/s
  Vector3 angular_velocity{0.0, 0.0, 0.0};  // rad/s
  Vector3 pivot{0.0, 0.0, 0.0};             // where the rotation axis passes at motion_start; resolved to point
  double motion_start = 0.0;                // s
  std::optional<double> motion_stop;        // s; none: moves to the end
  // A schedule instead of the one motion above: segment k runs over
  // [schedule[k][0], schedule[k][1]) at schedule_velocity[k] and
  // schedule_angular_velocity[k] (each list absent: zero); pivot is the
  // axis point at the first segment's start.
  std::optional<std::vector<Vector2>> schedule;                   // s, in time order, not overlapping
  std::optional<std::vector<Vector3>> schedule_velocity;          // m/s, one per segment
  std::optional<std::vector<Vector3>> schedule_angular_velocity;  // rad/s, one per segment
  std::string material;

  bool moves() const;
  // Signed distance of a point from the wall's surface at t = 0, positive on
  // the grains' side (kernels/rigid_wall.hpp's wall_gap; a finite cylinder's
  // ends ignored); the unit normal and axis of a parsed scene. A mesh: the
  // distance to its nearest triangle less its sphero-radius (either side;
  // every triangle is visited: for the start checks only).
  double distance(const Vector3& p) const;
  // A mesh vertex in the world: point + R(orientation) (scale v).
  Vector3 placed_vertex(const Vector3& v) const;
};

enum class CrossSection { Square, Triangle, Rectangle, Circle, Polygon };

// A grain shape of the [[shapes]] table, named by grains and fill
// generators: the convex hull of `vertices` scaled by `scale` is the core,
// dilated by `sphero_radius`. A shape given by `file` (an STL or OBJ mesh)
// takes the mesh's vertices as `vertices` when the scene is read, so the
// resolved scene states them and needs no file.
struct NamedShape {
  std::string name;
  std::string file;               // as written, relative to the scene file; "" where vertices are given
  std::vector<Vector3> vertices;  // core vertices before scaling (the mesh's, for a file)
  double scale = 1.0;             // factor on the vertex coordinates (0.001 for a mesh in mm)
  double sphero_radius = 0.0;     // m, not scaled
};

enum class GeneratorType { Column, SphereBed, Fill };

enum class FillRegionKind { Box, Cylinder };

// A grain generator of the [[generators]] table. The keys of one type are
// refused on a generator of the other (io/scene_schema.cpp); the members of
// the other type keep their defaults.
//   column: rounded Voronoi cells in a prism standing on z = base_z
//     (docs/runout_analysis.md, the column scene).
//   sphere_bed: equal spheres on a jittered simple-cubic lattice, `across` x
//     `across` sites a layer, filled layer by layer from z = 0 up, at rest; in
//     x, y it spans [0, across * spacing * diameter] (the bed of
//     core/sphere_bed.hpp, which bench/sphere_bed_bench.cpp pours).
struct Generator {
  GeneratorType type = GeneratorType::Column;
  std::string name;
  std::string material;
  std::int64_t seed = 0;
  // column
  CrossSection cross_section = CrossSection::Square;
  double side = 0.0;    // square, triangle (equilateral)
  double length = 0.0;  // rectangle, along x
  double width = 0.0;   // rectangle, along y
  double radius = 0.0;  // circle
  std::vector<Vector2> vertices;  // polygon, counter-clockwise, convex
  Vector2 center{0.0, 0.0};       // column axis (cross-section centroid) in the x-y plane
  double base_z = 0.0;
  double height = 0.0;
  double cell_size = 0.0;
  double sphero_radius = 0.0;
  double removal_fraction = 0.2;
  // sphere_bed, fill
  std::optional<std::int64_t> count;  // spheres (required); grains (fill: this or solid_fraction)
  // sphere_bed
  double diameter = 0.0;
  std::int64_t across = 0;  // lattice sites along x and along y
  double spacing = 1.1;     // lattice spacing / diameter, >= 1 + 2 jitter
  double jitter = 0.05;     // largest random offset per axis / diameter
  bool side_walls = true;   // four walls at the lattice's sides, of wall_material
  std::string wall_material;
  // fill
  std::string shape;  // name of a [[shapes]] entry
  FillRegionKind region = FillRegionKind::Box;
  Vector3 lo{0.0, 0.0, 0.0};          // box
  Vector3 hi{0.0, 0.0, 0.0};          // box
  Vector2 axis{0.0, 0.0};             // cylinder: its vertical axis at (x, y)
  double cylinder_radius = 0.0;       // cylinder
  Vector2 z_range{0.0, 0.0};          // cylinder: bottom, top
  std::optional<double> solid_fraction;  // solid volume of the grains / region volume
  double scale_min = 1.0;             // each grain: the shape scaled by s uniform in [scale_min, scale_max]
  double scale_max = 1.0;
};
// The run-out analysis (app/cmd_analyze.cpp) reads a generator as a column.
using ColumnGenerator = Generator;

enum class GrainShapeKind { Sphere, Box, Polyhedron, Named };

struct ExplicitGrain {
  GrainShapeKind shape = GrainShapeKind::Sphere;
  double radius = 0.0;                 // sphere
  Vector3 size{0.0, 0.0, 0.0};         // box: outer edge lengths, rounding included
  std::vector<Vector3> vertices;       // polyhedron: core vertices in the grain's frame
  double sphero_radius = 0.0;          // box, polyhedron
  std::string shape_name;              // named: a [[shapes]] entry
  Vector3 position{0.0, 0.0, 0.0};     // box, sphere: centre; polyhedron, named: origin of the vertices' frame
  Quaternion orientation{1.0, 0.0, 0.0, 0.0};
  Vector3 velocity{0.0, 0.0, 0.0};
  Vector3 angular_velocity{0.0, 0.0, 0.0};  // rad/s, world frame
  std::string material;
};

enum class SurfaceFrames { None, FirstAndLast, Every };

struct OutputSettings {
  double frame_interval = 0.01;   // s of simulated time between frames
  double series_interval = 0.0;   // s between energy/contact samples (resolved to frame_interval / 10 if absent)
  std::vector<std::string> fields{"position", "quaternion", "velocity", "angular_velocity"};
  double checkpoint_interval = 0.0;  // s of simulated time; 0: only at the end or on interruption
  double checkpoint_wall_interval = 600.0;  // s of wall time between checkpoints; 0: none by wall time
  SurfaceFrames surfaces = SurfaceFrames::FirstAndLast;
  // The force and torque on each wall in the series; none: where a wall moves.
  std::optional<bool> wall_loads;
  bool records_wall_loads(const std::vector<Wall>& walls) const;
};

// Whether any of the walls has a prescribed motion.
bool any_wall_moves(const std::vector<Wall>& walls);

struct Scene {
  std::string source;  // file the scene came from (for messages)
  // Where each key given in the file (or by --set) was written, as
  // "file:line", by key path ("simulation.dt", "materials[0].friction"):
  // for messages of later checks (the time step). Not part of the scene.
  std::map<std::string, std::string> key_places;
  // key_places' entry for `key_path`, or the source file.
  std::string place_of(const std::string& key_path) const;
  SimulationSettings simulation;
  Vector3 gravity{0.0, 0.0, -9.81};
  DomainSettings domain;
  std::vector<Material> materials;
  std::vector<Wall> walls;
  std::vector<NamedShape> shapes;
  std::vector<Generator> generators;
  std::vector<ExplicitGrain> grains;
  OutputSettings output;

  // Index of the material called `name`; throws std::out_of_range if absent
  // (cannot happen for a parsed scene: references are validated).
  std::size_t material_index(const std::string& name) const;
  // The shape called `name`; throws std::out_of_range if absent (validated as materials are).
  const NamedShape& shape_named(const std::string& name) const;
};

// Damping ratio zeta of a material: given directly, or from the restitution e
// of a linear spring-dashpot, zeta = -ln e / sqrt(pi^2 + ln^2 e).
double damping_ratio_of(const Material& material);

// The names used in scene files for the enumerations.
const char* to_string(EndCondition value);
const char* to_string(CrossSection value);
const char* to_string(GeneratorType value);
const char* to_string(GrainShapeKind value);
const char* to_string(SurfaceFrames value);

// Grain state fields of a frame (all written by default).
const std::vector<std::string>& known_frame_fields();
// Optional frame output, off by default: "contact_forces" (the touching
// grain pairs and the force on j from i, /contacts in run.h5).
constexpr const char* kContactForcesField = "contact_forces";
// Every value output.fields accepts: the grain state fields, then the optional ones.
std::vector<std::string> accepted_frame_fields();

}  // namespace talus::io
