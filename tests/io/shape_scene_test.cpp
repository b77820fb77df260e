// [[shapes]] and the fill generator, from scene text to built grains: a
// rounded octahedron read from an STL file has the exact volume (Steiner's
// formula) and the inertia of a regular octahedron; a vertex list and the
// same shape from a file give the same grain bit for bit; a fill places the
// count it is given, every grain inside its region, no two bounding spheres
// overlapping, the same for the same seed and otherwise not.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdio>

#include "io/scene_builder.hpp"
#include "io/scene_parser.hpp"
#include "io/scene_summary.hpp"
#include "io/triangle_mesh_file.hpp"
#include "work_files.hpp"
#include "tests/replaced_text.hpp"

namespace {

using talus::io::BuiltGrain;
using talus::io::BuiltScene;
using talus::io::Scene;
using talus::io::SceneError;
using talus::test::replaced;
using talus::test::work_dir;
using talus::test::write_file;

constexpr double kPi = 3.14159265358979323846;

const char* kBase = R"(
[simulation]
end = "duration"
duration = 0.01

[[materials]]
name = "stone"
density = 2500
normal_stiffness = 1000
restitution = 0.5
friction = 0.3

[[walls]]
name = "base"
material = "stone"
)";

std::string number(double v) {
  char text[64];
  std::snprintf(text, sizeof text, "%.17g", v);
  return text;
}

// The regular octahedron with vertices at +-c on the axes (edge sqrt(2) c), as ASCII STL.
std::string octahedron_stl(double c) {
  std::string out = "solid octahedron\n";
  for (int sx : {1, -1})
    for (int sy : {1, -1})
      for (int sz : {1, -1}) {
        const std::string x = number(sx * c) + " 0 0", y = "0 " + number(sy * c) + " 0", z = "0 0 " + number(sz * c);
        // (x, y, z) is counter-clockwise seen from outside where sx sy sz > 0; a reflection turns it.
        const bool ccw = sx * sy * sz > 0;
        out += "facet normal 0 0 0\nouter loop\nvertex " + x + "\nvertex " + (ccw ? y : z) + "\nvertex " +
               (ccw ? z : y) + "\nendloop\nendfacet\n";
      }
  return out + "endsolid octahedron\n";
}

BuiltScene build(const std::string& name, const std::string& text, Scene* scene_out = nullptr) {
  Scene scene = talus::io::parse_scene_file(write_file(name, text).string());
  BuiltScene built = talus::io::build_scene(scene);
  if (scene_out) *scene_out = scene;
  return built;
}

std::string error_of(const std::string& name, const std::string& text) {
  try {
    build(name, text);
  } catch (const SceneError& error) {
    return error.what();
  }
  return "";
}

// One named octahedron of half-diagonal c (edge a = sqrt 2 c), rounding r.
std::string octahedron_scene(double c, double r) {
  write_file("octahedron.stl", octahedron_stl(1.0));
  return std::string(kBase) + "\n[[shapes]]\nname = \"octahedron\"\nfile = \"octahedron.stl\"\nscale = " + number(c) +
         "\nsphero_radius = " + number(r) +
         "\n\n[[grains]]\nshape = \"named\"\nshape_name = \"octahedron\"\nposition = [0.1, 0.2, 0.3]\n"
         "material = \"stone\"\n";
}

}  // namespace

// Steiner's formula for a convex core K dilated by a ball of radius r:
// V = V_K + S_K r + M_K r^2 + 4/3 pi r^3, M_K = 1/2 sum over edges of length x
// exterior dihedral angle. The regular octahedron of edge a: V_K = sqrt(2)/3
// a^3, S_K = 2 sqrt(3) a^2, 12 edges of exterior angle pi - acos(-1/3).
TEST(ShapeScene, OctahedronFromStlHasTheExactVolume) {
  const double c = 0.002, r = 0.0004, a = std::sqrt(2.0) * c;
  const BuiltScene built = build("octahedron_volume.toml", octahedron_scene(c, r));
  ASSERT_EQ(built.grains.size(), 1u);
  const BuiltGrain& g = built.grains[0];
  const double exterior = kPi - std::acos(-1.0 / 3.0);
  const double volume = std::sqrt(2.0) / 3.0 * a * a * a + 2.0 * std::sqrt(3.0) * a * a * r + 6.0 * a * exterior * r * r +
                        4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(g.volume, volume, 1e-12 * volume);
  EXPECT_NEAR(g.mass, 2500.0 * volume, 1e-12 * 2500.0 * volume);
  // The centre of mass is the vertices' origin, placed at `position`; the bounding radius is c + r.
  EXPECT_NEAR(g.position[0], 0.1, 1e-15);
  EXPECT_NEAR(g.position[1], 0.2, 1e-15);
  EXPECT_NEAR(g.position[2], 0.3, 1e-15);
  EXPECT_NEAR(g.bounding_radius, c + r, 1e-12 * c);
  // Cubic symmetry makes the inertia isotropic, rounding included.
  for (int k = 1; k < 3; ++k) EXPECT_NEAR(g.principal_inertia[k], g.principal_inertia[0], 1e-10 * g.principal_inertia[0]);
}

// A solid regular octahedron of edge a and mass m has I = m a^2 / 10 about
// any axis through its centre. With r = 1e-6 a the rounding adds a share of
// order (surface x r) / volume = 7.3 r / a to the mass and inertia: the
// core's I within 1e-4 relative.
TEST(ShapeScene, OctahedronFromStlHasTheInertiaOfARegularOctahedron) {
  const double c = 0.002, a = std::sqrt(2.0) * c, r = 1e-6 * a;
  const BuiltScene built = build("octahedron_inertia.toml", octahedron_scene(c, r));
  ASSERT_EQ(built.grains.size(), 1u);
  const double core_mass = 2500.0 * std::sqrt(2.0) / 3.0 * a * a * a;
  const double inertia = core_mass * a * a / 10.0;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(built.grains[0].principal_inertia[k], inertia, 1e-4 * inertia) << k;
  EXPECT_NEAR(built.grains[0].mass, core_mass, 1e-4 * core_mass);
}

// One path for every polyhedral core: the mesh's vertices, the same numbers
// as a vertex list, and an explicit polyhedron grain of them are one grain.
TEST(ShapeScene, VertexListAndFileGiveTheSameGrainBitForBit) {
  // The file in m, so that the vertex list and the polyhedron grain need no scale.
  const std::filesystem::path mesh_path = write_file("octahedron_m.stl", octahedron_stl(0.0021));
  const talus::io::TriangleMesh mesh = talus::io::read_triangle_mesh(mesh_path.string());
  ASSERT_EQ(mesh.vertices.size(), 6u);
  std::string list = "[";
  for (const auto& v : mesh.vertices)
    list += (list.size() > 1 ? ", [" : "[") + number(v[0]) + ", " + number(v[1]) + ", " + number(v[2]) + "]";
  list += "]";
  const std::string grain_place = "position = [0.01, 0.02, 0.03]\norientation = [0.8, 0.36, 0.48, 0]\nmaterial = \"stone\"\n";
  const std::string text = std::string(kBase) +
                           "\n[[shapes]]\nname = \"from_file\"\nfile = \"octahedron_m.stl\"\nsphero_radius = 0.0003\n"
                           "\n[[shapes]]\nname = \"from_list\"\nvertices = " + list + "\nsphero_radius = 0.0003\n"
                           "\n[[grains]]\nshape = \"named\"\nshape_name = \"from_file\"\n" + grain_place +
                           "\n[[grains]]\nshape = \"named\"\nshape_name = \"from_list\"\n" + grain_place +
                           "\n[[grains]]\nshape = \"polyhedron\"\nvertices = " + list + "\nsphero_radius = 0.0003\n" +
                           grain_place;
  Scene scene;
  const BuiltScene built = build("same_grain.toml", text, &scene);
  ASSERT_EQ(built.grains.size(), 3u);
  for (std::size_t k = 1; k < 3; ++k) {
    const BuiltGrain &a = built.grains[0], &b = built.grains[k];
    EXPECT_EQ(a.position, b.position) << k;
    EXPECT_EQ(a.orientation, b.orientation) << k;
    EXPECT_EQ(a.volume, b.volume) << k;
    EXPECT_EQ(a.mass, b.mass) << k;
    EXPECT_EQ(a.principal_inertia, b.principal_inertia) << k;
    EXPECT_EQ(a.bounding_radius, b.bounding_radius) << k;
    const auto &sa = built.shapes[a.shape], &sb = built.shapes[b.shape];
    ASSERT_EQ(sa.vertices.size(), sb.vertices.size());
    for (std::size_t v = 0; v < sa.vertices.size(); ++v) EXPECT_EQ(sa.vertices[v], sb.vertices[v]) << k << " " << v;
    ASSERT_EQ(sa.faces.size(), sb.faces.size());
    for (std::size_t f = 0; f < sa.faces.size(); ++f) {
      EXPECT_EQ(sa.faces[f].normal, sb.faces[f].normal);
      EXPECT_EQ(sa.faces[f].offset, sb.faces[f].offset);
      EXPECT_EQ(sa.faces[f].loop, sb.faces[f].loop);
    }
  }
  // The resolved scene states the file's vertices, not the file, and reads back to itself.
  const std::string resolved = talus::io::resolved_scene_toml(scene);
  EXPECT_EQ(resolved.find("octahedron_m.stl"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("name = \"from_file\"\nvertices = [["), std::string::npos) << resolved;
  EXPECT_EQ(talus::io::resolved_scene_toml(talus::io::parse_scene_text(resolved, scene.source)), resolved);
}

TEST(ShapeScene, BadShapesAreRefusedByKey) {
  const std::string shape = "\n[[shapes]]\nname = \"cube\"\n";
  const std::string cube = "vertices = [[0,0,0],[1,0,0],[0,1,0],[1,1,0],[0,0,1],[1,0,1],[0,1,1],[1,1,1]]\n";
  const std::string grain = "\n[[grains]]\nshape = \"named\"\nshape_name = \"cube\"\nposition = [0, 0, 1]\nmaterial = \"stone\"\n";
  write_file("flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 4 3\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {shape + cube + "file = \"cube.stl\"\nsphero_radius = 0.1\n" + grain,
       "shapes[0]: give exactly one of 'vertices' (the core's vertices, m) and 'file'"},
      {shape + "sphero_radius = 0.1\n" + grain, "shapes[0]: give exactly one of 'vertices'"},
      {shape + "file = \"flat.obj\"\nsphero_radius = 0.1\n" + grain,
       "shapes[0].file: impossible geometry: the vertices are coplanar"},
      {shape + cube + "sphero_radius = 0.1\n" + shape + cube + "sphero_radius = 0.1\n" + grain,
       "shapes[1].name: shape \"cube\" is defined twice"},
      {shape + cube + "sphero_radius = 0.1\n" + "\n[[grains]]\nshape = \"named\"\nposition = [0, 0, 1]\nmaterial = \"stone\"\n",
       "grains[0].shape_name: missing required key 'shape_name' (a string), needed where shape is named"},
      {grain, "grains[0].shape_name: no shape called \"cube\": the scene has no [[shapes]]; add one named \"cube\""},
      {shape + cube + "sphero_radius = 0.1\n" +
           "\n[[grains]]\nshape = \"named\"\nshape_name = \"cube\"\nposition = [0, 0, 0]\nmaterial = \"stone\"\n",
       "grains[0].position: the grain starts 0.1 m inside wall \"base\""},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string message = error_of("bad_shape_" + std::to_string(k) + ".toml", std::string(kBase) + cases[k].first);
    EXPECT_NE(message.find(cases[k].second), std::string::npos) << k << ": " << message;
    EXPECT_NE(message.find("bad_shape_" + std::to_string(k) + ".toml:"), std::string::npos) << k << ": " << message;
  }
}

namespace {

// A fill of octahedra (vertices +-2 mm, rounding 0.3 mm) with the region's keys `region`.
std::string fill_scene(const std::string& region, const std::string& extra = "count = 50\n") {
  return std::string(kBase) +
         "\n[[shapes]]\nname = \"octahedron\"\n"
         "vertices = [[0.002, 0, 0], [-0.002, 0, 0], [0, 0.002, 0], [0, -0.002, 0], [0, 0, 0.002], [0, 0, -0.002]]\n"
         "sphero_radius = 0.0003\n"
         "\n[[generators]]\ntype = \"fill\"\nname = \"fill\"\nshape = \"octahedron\"\n" + region + extra +
         "material = \"stone\"\n";
}

const std::string kBox = "region = \"box\"\nlo = [0, 0, 0.001]\nhi = [0.03, 0.02, 0.04]\n";
const std::string kCylinder = "region = \"cylinder\"\naxis = [0.01, -0.02]\ncylinder_radius = 0.015\nz_range = [0.001, 0.04]\n";

// World points of a grain's core.
std::vector<Eigen::Vector3d> world_core(const BuiltScene& built, const BuiltGrain& g) {
  const Eigen::Quaterniond q(g.orientation[0], g.orientation[1], g.orientation[2], g.orientation[3]);
  const Eigen::Vector3d x(g.position[0], g.position[1], g.position[2]);
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3d& v : built.shapes[g.shape].vertices) points.push_back(x + q * v);
  return points;
}

void expect_apart(const BuiltScene& built) {
  for (std::size_t i = 0; i < built.grains.size(); ++i)
    for (std::size_t j = i + 1; j < built.grains.size(); ++j) {
      const BuiltGrain &a = built.grains[i], &b = built.grains[j];
      const double d = std::hypot(a.position[0] - b.position[0], a.position[1] - b.position[1], a.position[2] - b.position[2]);
      EXPECT_GE(d, a.bounding_radius + b.bounding_radius) << i << " " << j;
    }
}

}  // namespace

TEST(FillScene, BoxHoldsTheCountApartAtRestWithScalesInRange) {
  const BuiltScene built = build("fill_box.toml", fill_scene(kBox, "count = 50\nscale_min = 0.8\nscale_max = 1.2\n"));
  ASSERT_EQ(built.grains.size(), 50u);
  // The octahedron at scale 1, for its volume.
  const BuiltScene one = build("fill_one.toml", fill_scene(kBox, "count = 1\n"));
  const double unit_volume = one.grains[0].volume;
  double smallest = 1e9, largest = 0.0;
  for (const BuiltGrain& g : built.grains) {
    const double r = built.shapes[g.shape].sphero_radius;
    for (const Eigen::Vector3d& p : world_core(built, g)) {
      EXPECT_GE(p.x() - r, 0.0);
      EXPECT_LE(p.x() + r, 0.03);
      EXPECT_GE(p.y() - r, 0.0);
      EXPECT_LE(p.y() + r, 0.02);
      EXPECT_GE(p.z() - r, 0.001);
      EXPECT_LE(p.z() + r, 0.04);
    }
    EXPECT_EQ(g.velocity, (talus::io::Vector3{0, 0, 0}));
    EXPECT_EQ(g.angular_velocity, (talus::io::Vector3{0, 0, 0}));
    EXPECT_EQ(g.generator, 0);
    // A scaled copy, rounding included: volume s^3 V(1), s in [0.8, 1.2].
    const double s = std::cbrt(g.volume / unit_volume);
    smallest = std::min(smallest, s), largest = std::max(largest, s);
    EXPECT_NEAR(r, 0.0003 * s, 1e-9 * r);
  }
  EXPECT_GE(smallest, 0.8 - 1e-9);
  EXPECT_LE(largest, 1.2 + 1e-9);
  EXPECT_LT(smallest, 0.9);  // 50 uniform draws span the range
  EXPECT_GT(largest, 1.1);
  expect_apart(built);
}

TEST(FillScene, CylinderHoldsTheCountApart) {
  const BuiltScene built = build("fill_cylinder.toml", fill_scene(kCylinder));
  ASSERT_EQ(built.grains.size(), 50u);
  EXPECT_EQ(built.shapes.size(), 1u);  // one size: one shape shared
  for (const BuiltGrain& g : built.grains) {
    const double r = built.shapes[g.shape].sphero_radius;
    for (const Eigen::Vector3d& p : world_core(built, g)) {
      EXPECT_LE(std::hypot(p.x() - 0.01, p.y() + 0.02) + r, 0.015);
      EXPECT_GE(p.z() - r, 0.001);
      EXPECT_LE(p.z() + r, 0.04);
    }
  }
  expect_apart(built);
}

TEST(FillScene, SameSeedSamePlacementOtherSeedAnother) {
  const std::string text = fill_scene(kBox, "count = 20\nscale_min = 0.9\nscale_max = 1.1\nseed = 5\n");
  const BuiltScene a = build("fill_seed_a.toml", text), b = build("fill_seed_b.toml", text);
  const BuiltScene c = build("fill_seed_c.toml", replaced(text, "seed = 5", "seed = 6"));
  ASSERT_EQ(a.grains.size(), 20u);
  ASSERT_EQ(c.grains.size(), 20u);
  std::size_t moved = 0;
  for (std::size_t k = 0; k < a.grains.size(); ++k) {
    EXPECT_EQ(a.grains[k].position, b.grains[k].position);
    EXPECT_EQ(a.grains[k].orientation, b.grains[k].orientation);
    EXPECT_EQ(a.grains[k].volume, b.grains[k].volume);
    moved += a.grains[k].position != c.grains[k].position && a.grains[k].orientation != c.grains[k].orientation;
  }
  EXPECT_EQ(moved, a.grains.size());
}

// Two fills of one region mix two shapes: the second keeps clear of the first's grains.
TEST(FillScene, TwoFillsOfOneRegionMixShapesApart) {
  const std::string cube_fill =
      "\n[[shapes]]\nname = \"cube\"\n"
      "vertices = [[0,0,0],[0.003,0,0],[0,0.003,0],[0.003,0.003,0],[0,0,0.003],[0.003,0,0.003],[0,0.003,0.003],"
      "[0.003,0.003,0.003]]\nsphero_radius = 0.0002\n"
      "\n[[generators]]\ntype = \"fill\"\nname = \"cubes\"\nshape = \"cube\"\n" + kBox +
      "count = 25\nmaterial = \"stone\"\n";
  const BuiltScene built = build("fill_mix.toml", fill_scene(kBox, "count = 25\n") + cube_fill);
  ASSERT_EQ(built.grains.size(), 50u);
  for (std::size_t k = 0; k < 50; ++k) EXPECT_EQ(built.grains[k].generator, k < 25 ? 0 : 1);
  EXPECT_EQ(built.shapes.size(), 2u);
  expect_apart(built);
}

// Grains are added until their solid volume reaches the fraction: the last one takes it there.
TEST(FillScene, SolidFractionIsReachedByTheLastGrain) {
  Scene scene;
  const BuiltScene built = build("fill_fraction.toml", fill_scene(kCylinder, "solid_fraction = 0.05\n"), &scene);
  const double region = kPi * 0.015 * 0.015 * 0.039;
  double volume = 0.0;
  for (const BuiltGrain& g : built.grains) volume += g.volume;
  ASSERT_FALSE(built.grains.empty());
  EXPECT_GE(volume, 0.05 * region);
  EXPECT_LT(volume - built.grains.back().volume, 0.05 * region);
  // talus inspect states what the fill placed.
  const talus::io::SceneSummary summary = talus::io::summarize(scene, built);
  ASSERT_EQ(summary.fills.size(), 1u);
  EXPECT_EQ(summary.fills[0].grains, static_cast<std::int64_t>(built.grains.size()));
  EXPECT_NEAR(summary.fills[0].region_volume, region, 1e-15);
  EXPECT_NEAR(summary.fills[0].solid_fraction, volume / region, 1e-12);
  const std::string text = talus::io::format_summary(summary, "Serial", 1);
  EXPECT_NE(text.find("fill       fill: " + std::to_string(built.grains.size()) + " grains, solid fraction 0.05"),
            std::string::npos)
      << text;
}

TEST(FillScene, BadFillsAreRefusedByKeyWithTheFix) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {fill_scene(kBox, "count = 5000\n"),
       "generators[0].count: generators[0] (fill \"fill\"): placed "},
      {fill_scene(kBox, "count = 5000\n"), "Lower count, enlarge the region"},
      {fill_scene(kBox, "solid_fraction = 0.5\n"), "generators[0].solid_fraction: generators[0] (fill \"fill\"): placed "},
      {fill_scene(kBox, "count = 5\nsolid_fraction = 0.1\n"),
       "generators[0]: give exactly one of 'count' (grains) and 'solid_fraction'"},
      {fill_scene(kBox, ""), "generators[0]: give exactly one of 'count' (grains) and 'solid_fraction'"},
      {fill_scene(kBox, "count = 5\nscale_min = 1.2\nscale_max = 1.1\n"),
       "generators[0].scale_max: scale_max 1.1 is less than scale_min 1.2"},
      {fill_scene("region = \"box\"\nlo = [0, 0, 0]\nhi = [0.03, 0.003, 0.04]\n"),
       "generators[0].hi: generators[0] (fill \"fill\"): the grains' bounding sphere (diameter 0.0046 m at scale_max) "
       "does not fit in the region"},
      {fill_scene("region = \"box\"\nlo = [0, 0, 0]\nhi = [0.03, 0, 0.04]\n"), "generators[0].hi: the box must have hi > lo"},
      {fill_scene("region = \"box\"\nlo = [0, 0, -0.01]\nhi = [0.03, 0.03, 0.04]\n"),
       "grains of fill \"fill\" start with their core behind wall \"base\""},
      {fill_scene("region = \"cylinder\"\naxis = [0, 0]\ncylinder_radius = 0.01\nz_range = [0.04, 0.01]\n"),
       "generators[0].z_range: z_range is [bottom, top] with top > bottom"},
      {fill_scene(kCylinder + "lo = [0, 0, 0]\n"), "generators[0].lo: applies only where region is box"},
      {replaced(fill_scene(kBox), "shape = \"octahedron\"\nregion", "shape = \"octahedra\"\nregion"), "generators[0].shape: no shape called \"octahedra\" (did you mean \"octahedron\"?)"},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string name = "bad_fill_" + std::to_string(k) + ".toml";
    const std::string message = error_of(name, cases[k].first);
    EXPECT_NE(message.find(cases[k].second), std::string::npos) << k << ": " << message;
    EXPECT_NE(message.find(name + ":"), std::string::npos) << k << ": " << message;
  }
}
