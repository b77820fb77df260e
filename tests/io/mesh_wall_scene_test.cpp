// [[walls]] type = "mesh", from scene text to the engine's wall: a mesh read
// from ASCII STL, binary STL and OBJ gives the same triangles, placed at
// point + R(orientation) (scale v); the resolved scene states the vertices
// and triangles, not the file, and reads back to itself; bad mesh walls are
// refused with the file, the key and the fix.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "io/engine_setup.hpp"
#include "io/scene_builder.hpp"
#include "io/scene_parser.hpp"
#include "tests/work_files.hpp"

namespace {

using talus::io::Scene;
using talus::io::SceneError;
using talus::test::write_file;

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

[[grains]]
shape = "sphere"
radius = 0.005
position = [0, 0, 0.02]
material = "stone"
)";

// The unit square in mm as two triangles, (0,0,0) (1,0,0) (1,1,0) and (0,0,0) (1,1,0) (0,1,0).
const double kSquare[2][3][3] = {{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}}, {{0, 0, 0}, {1, 1, 0}, {0, 1, 0}}};

std::string ascii_stl() {
  std::string out = "solid square\n";
  for (const auto& t : kSquare) {
    out += "facet normal 0 0 1\nouter loop\n";
    for (const auto& v : t)
      out += "vertex " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
    out += "endloop\nendfacet\n";
  }
  return out + "endsolid square\n";
}

std::string binary_stl() {
  std::string out(80, ' ');
  const std::uint32_t n = 2;
  out.append(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : kSquare) {
    const float normal[3] = {0, 0, 1};
    out.append(reinterpret_cast<const char*>(normal), 12);
    for (const auto& v : t) {
      const float p[3] = {float(v[0]), float(v[1]), float(v[2])};
      out.append(reinterpret_cast<const char*>(p), 12);
    }
    out.append(2, '\0');
  }
  return out;
}

std::string obj() { return "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n"; }

std::string mesh_wall(const std::string& keys) {
  return "\n[[walls]]\nname = \"floor\"\ntype = \"mesh\"\nmaterial = \"stone\"\n" + keys;
}

// Turned 90 degrees about z, in mm, its origin at (0.1, 0.2, 0.3).
const std::string kPlacement =
    "scale = 0.001\npoint = [0.1, 0.2, 0.3]\norientation = [0.7071067811865476, 0, 0, 0.7071067811865476]\n"
    "sphero_radius = 0.0001\n";

std::string error_of(const std::string& name, const std::string& text) {
  try {
    Scene scene = talus::io::parse_scene_file(write_file(name, text).string());
    talus::io::build_scene(scene);
  } catch (const SceneError& error) {
    return error.what();
  }
  return "";
}

TEST(MeshWallScene, StlAndObjFilesGiveThePlacedTriangles) {
  write_file("square_ascii.stl", ascii_stl());
  write_file("square_binary.stl", binary_stl());
  write_file("square.obj", obj());
  for (const char* file : {"square_ascii.stl", "square_binary.stl", "square.obj"}) {
    Scene scene = talus::io::parse_scene_file(
        write_file("mesh_wall.toml", std::string(kBase) + mesh_wall("file = \"" + std::string(file) + "\"\n" +
                                                                      kPlacement))
            .string());
    ASSERT_EQ(scene.walls.size(), 1u);
    ASSERT_EQ(scene.walls[0].vertices.size(), 4u) << file;
    ASSERT_EQ(scene.walls[0].triangles.size(), 2u) << file;
    talus::io::BuiltScene built = talus::io::prepare_scene(scene);
    const talus::SceneDescription d = talus::io::engine_scene(scene, built);
    ASSERT_EQ(d.walls.size(), 1u);
    const talus::WallDescription& w = d.walls[0];
    EXPECT_EQ(w.kind, talus::WallKind::Mesh);
    EXPECT_EQ(w.sphero_radius, 0.0001);
    ASSERT_EQ(w.mesh_triangles.size(), 2u);
    // Each triangle's corners: (x, y) mm turned to (-y, x) m, then moved.
    for (std::size_t t = 0; t < 2; ++t)
      for (int c = 0; c < 3; ++c) {
        const auto& v = kSquare[t][c];
        const talus::Array3& p = w.mesh_vertices[static_cast<std::size_t>(w.mesh_triangles[t][c])];
        EXPECT_NEAR(p[0], 0.1 - 0.001 * v[1], 1e-15) << file << " " << t << " " << c;
        EXPECT_NEAR(p[1], 0.2 + 0.001 * v[0], 1e-15) << file << " " << t << " " << c;
        EXPECT_NEAR(p[2], 0.3, 1e-15) << file << " " << t << " " << c;
      }
    // The resolved scene states the triangles, not the file, and reads back to itself.
    const std::string resolved = talus::io::resolved_scene_toml(scene);
    EXPECT_EQ(resolved.find(file), std::string::npos) << resolved;
    EXPECT_NE(resolved.find("triangles = [["), std::string::npos) << resolved;
    EXPECT_EQ(talus::io::resolved_scene_toml(talus::io::parse_scene_text(resolved, scene.source)), resolved);
  }
}

TEST(MeshWallScene, BadMeshWallsAreRefusedByKey) {
  write_file("square_ok.obj", obj());
  write_file("broken.obj", "v 0 0 0\nv 1 0 0\nf 1 2 7\n");
  const std::string given = "vertices = [[0, 0, 0], [1, 0, 0], [1, 1, 0]]\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {mesh_wall("file = \"nowhere.stl\"\nsphero_radius = 0.001\n"), "walls[0].file: no mesh file"},
      {mesh_wall("file = \"square_ok.obj\"\n" + given + "triangles = [[0, 1, 2]]\nsphero_radius = 0.001\n"),
       "walls[0]: a mesh wall needs exactly one of 'file'"},
      {mesh_wall(given + "sphero_radius = 0.001\n"), "walls[0]: a mesh wall needs exactly one of 'file'"},
      {mesh_wall(given + "triangles = [[0, 1, 3]]\nsphero_radius = 0.001\n"),
       "walls[0].triangles: triangle 0 names vertex 3"},
      {mesh_wall(given + "triangles = [[0, 1, 1.5]]\nsphero_radius = 0.001\n"),
       "walls[0].triangles: triangle 0 names vertex 1.5"},
      {mesh_wall("vertices = [[0, 0, 0], [1, 0, 0], [2, 0, 0]]\ntriangles = [[0, 1, 2]]\nsphero_radius = 0.001\n"),
       "walls[0].triangles: impossible geometry: triangle 0 has no area"},
      {mesh_wall("file = \"broken.obj\"\nsphero_radius = 0.001\n"), "walls[0].file: cannot read the mesh"},
      {mesh_wall("file = \"square_ok.obj\"\n"), "walls[0].sphero_radius"},
      {mesh_wall("file = \"square_ok.obj\"\nsphero_radius = 0.001\norientation = [2, 0, 0, 0]\n"),
       "walls[0].orientation: the orientation must be a unit quaternion"},
      {mesh_wall("file = \"square_ok.obj\"\nsphero_radius = 0.001\nnormal = [0, 0, 1]\n"), "walls[0].normal"},
      // The sphere (r 5 mm at z = 2 cm) over a floor 1.8 cm up (surface 1.9 cm): it starts 4 mm into the mesh.
      {mesh_wall("file = \"square_ok.obj\"\nsphero_radius = 0.001\nscale = 0.1\npoint = [-0.05, -0.05, 0.018]\n"),
       "grains[0].position: the grain starts 0.0039"},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string name = "bad_mesh_wall_" + std::to_string(k) + ".toml";
    const std::string message = error_of(name, std::string(kBase) + cases[k].first);
    EXPECT_NE(message.find(cases[k].second), std::string::npos) << k << ": " << message;
    EXPECT_NE(message.find(name + ":"), std::string::npos) << k << ": " << message;
  }
}

}  // namespace
