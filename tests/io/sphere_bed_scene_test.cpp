// The sphere_bed generator of scene files: a bed parses and builds the
// spheres it states, inside its side walls and on the base; the engine gets
// the bed core/sphere_bed.hpp makes (the bench's) and pours it to rest; bad
// values and keys of the other generator type are refused, naming the key.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <string>
#include <vector>

#include "core/simulation.hpp"
#include "core/sphere_bed.hpp"
#include "io/engine_setup.hpp"
#include "io/scene_builder.hpp"
#include "io/scene_parser.hpp"
#include "tests/replaced_text.hpp"

namespace {

using talus::io::BuiltScene;
using talus::test::replaced;
using talus::io::GeneratorType;
using talus::io::parse_scene_text;
using talus::io::Scene;
using talus::io::SceneError;

// 500 spheres of 2 mm, 8 x 8 a layer: 7 full layers and 52 on top.
const char* kBedScene = R"(
[simulation]
end = "duration"
duration = 0.01

[[materials]]
name = "glass"
density = 2650
normal_stiffness = 100
tangential_stiffness = 28.571428571428573
restitution = 0.2
friction = 0.4

[[walls]]
name = "base"
material = "glass"

[[generators]]
type = "sphere_bed"
count = 500
diameter = 0.002
across = 8
spacing = 1.05
jitter = 0.02
material = "glass"
)";

// The messages of the SceneError that parsing `text` throws ("" if none is thrown).
std::string error_of(const std::string& text, const std::vector<std::string>& overrides = {}) {
  try {
    parse_scene_text(text, "scene.toml", overrides);
  } catch (const SceneError& error) {
    return error.what();
  }
  return "";
}

std::size_t error_count(const std::string& text) {
  try {
    parse_scene_text(text, "scene.toml");
  } catch (const SceneError& error) {
    return error.messages().size();
  }
  return 0;
}

TEST(SphereBedScene, BuildsTheStatedSpheresInsideTheWalls) {
  Scene scene = parse_scene_text(kBedScene, "scene.toml");
  ASSERT_EQ(scene.generators.size(), 1u);
  const auto& g = scene.generators[0];
  EXPECT_EQ(g.type, GeneratorType::SphereBed);
  EXPECT_EQ(g.name, "sphere_bed");
  EXPECT_TRUE(g.side_walls);           // default
  EXPECT_EQ(g.wall_material, "glass");  // derived: the grains' material
  EXPECT_EQ(g.seed, 1);                 // simulation.seed + 0

  const BuiltScene built = talus::io::build_scene(scene);
  const double d = 0.002, r = 0.001, a = 1.05 * d, width = 8 * a;
  ASSERT_EQ(built.grains.size(), 500u);
  ASSERT_EQ(built.shapes.size(), 1u);  // one sphere shape for the whole bed
  EXPECT_TRUE(built.shapes[0].is_sphere());
  EXPECT_DOUBLE_EQ(built.shapes[0].sphero_radius, r);
  const double mass = 2650 * 4.0 / 3.0 * std::acos(-1.0) * r * r * r;
  int lowest_layer = 0;
  for (const auto& grain : built.grains) {
    EXPECT_EQ(grain.generator, 0);
    EXPECT_DOUBLE_EQ(grain.bounding_radius, r);
    EXPECT_NEAR(grain.mass, mass, 1e-12 * mass);
    // Inside the side walls and above the base, clear of them by (a - d) / 2 - jitter d.
    const double clearance = 0.5 * (a - d) - 0.02 * d - 1e-12;
    EXPECT_GE(grain.position[0] - r, clearance);
    EXPECT_LE(grain.position[0] + r, width - clearance);
    EXPECT_GE(grain.position[1] - r, clearance);
    EXPECT_LE(grain.position[1] + r, width - clearance);
    EXPECT_GE(grain.position[2] - r, (a - d) - 0.02 * d - 1e-12);
    if (grain.position[2] < a) ++lowest_layer;
  }
  EXPECT_EQ(lowest_layer, 64);
  // 8 layers: the top one starts at r + 7 a + (a - d), within the jitter.
  EXPECT_NEAR(built.hi[2], r + 7 * a + (a - d) + r, 0.02 * d + 1e-12);

  // The four side walls, facing the bed, of the wall material.
  ASSERT_EQ(built.walls.size(), 4u);
  const std::vector<std::pair<talus::io::Vector3, talus::io::Vector3>> expected = {
      {{0, 0, 0}, {1, 0, 0}}, {{width, 0, 0}, {-1, 0, 0}}, {{0, 0, 0}, {0, 1, 0}}, {{0, width, 0}, {0, -1, 0}}};
  for (std::size_t w = 0; w < 4; ++w) {
    EXPECT_EQ(built.walls[w].material, "glass");
    for (int k = 0; k < 3; ++k) {
      EXPECT_DOUBLE_EQ(built.walls[w].point[k], expected[w].first[k]) << w;
      EXPECT_DOUBLE_EQ(built.walls[w].normal[k], expected[w].second[k]) << w;
    }
  }
  EXPECT_EQ(scene.walls.size(), 1u);  // the scene's own walls are left alone
  // Skin and capacities of a sphere scene, made explicit.
  EXPECT_DOUBLE_EQ(*scene.simulation.skin, 0.1 * d);
  EXPECT_EQ(*scene.simulation.pairs_per_grain, 8);
}

TEST(SphereBedScene, WithoutSideWallsTheGeneratorAddsNone) {
  Scene scene = parse_scene_text(replaced(kBedScene, "jitter = 0.02", "jitter = 0.02\nside_walls = false"), "s.toml");
  const BuiltScene built = talus::io::build_scene(scene);
  EXPECT_EQ(built.grains.size(), 500u);
  EXPECT_TRUE(built.walls.empty());
  EXPECT_EQ(talus::io::engine_scene(scene, built).walls.size(), 1u);  // the base only
}

// The engine's input from the scene file is the bed make_poured_sphere_bed
// makes of the same spec: the same spheres,
// bit for bit, and the same base and side walls in the same order.
TEST(SphereBedScene, EngineGetsTheCoreBed) {
  Scene scene = parse_scene_text(kBedScene, "scene.toml");
  const BuiltScene built = talus::io::prepare_scene(scene);
  const talus::SceneDescription from_file = talus::io::engine_scene(scene, built);

  talus::SphereBedSpec spec;
  spec.grain_count = 500;
  spec.grains_across = 8;
  spec.diameter = 0.002;
  spec.density = 2650;
  spec.spacing = 1.05;
  spec.jitter = 0.02;
  spec.seed = 1;
  talus::Material m;
  m.normal_stiffness = 100;
  m.tangential_stiffness = 2.0 / 7.0 * m.normal_stiffness;
  m.damping_ratio = talus::damping_ratio_from_restitution(0.2);
  m.friction = 0.4;
  spec.grain_material = m;
  spec.wall_material = m;
  const talus::SceneDescription core = talus::make_poured_sphere_bed(spec);

  ASSERT_EQ(from_file.grains.size(), core.grains.size());
  for (std::size_t i = 0; i < core.grains.size(); ++i) {
    for (int k = 0; k < 3; ++k) ASSERT_EQ(from_file.grains[i].position[k], core.grains[i].position[k]) << i;
    EXPECT_EQ(from_file.grains[i].mass, core.grains[i].mass) << i;
    EXPECT_EQ(from_file.grains[i].principal_inertia[0], core.grains[i].principal_inertia[0]) << i;
    EXPECT_EQ(from_file.grains[i].velocity, core.grains[i].velocity) << i;
  }
  ASSERT_EQ(from_file.walls.size(), core.walls.size());
  for (std::size_t w = 0; w < core.walls.size(); ++w) {
    EXPECT_EQ(from_file.walls[w].point, core.walls[w].point) << w;
    EXPECT_EQ(from_file.walls[w].normal, core.walls[w].normal) << w;
    EXPECT_DOUBLE_EQ(from_file.walls[w].material.friction, m.friction) << w;
    EXPECT_DOUBLE_EQ(from_file.walls[w].material.damping_ratio, m.damping_ratio) << w;
  }
  ASSERT_EQ(from_file.materials.size(), 1u);
  EXPECT_DOUBLE_EQ(from_file.materials[0].normal_stiffness, m.normal_stiffness);
  EXPECT_DOUBLE_EQ(from_file.materials[0].tangential_stiffness, m.tangential_stiffness);
  EXPECT_DOUBLE_EQ(from_file.skin, core.skin);
}

// The engine, built as talus run builds it, pours a small bed to rest inside
// its walls.
TEST(SphereBedScene, PoursToRestInsideTheWalls) {
  const std::string small =
      replaced(replaced(kBedScene, "count = 500", "count = 100"), "across = 8", "across = 5");
  Scene scene = parse_scene_text(small, "scene.toml", {"simulation.safety_factor=0.1"});
  const BuiltScene built = talus::io::prepare_scene(scene);
  talus::Simulation sim(talus::io::engine_scene(scene, built), talus::io::engine_settings(scene, built));
  const double d = 0.002, width = 5 * 1.05 * d, m = built.grains[0].mass;
  EXPECT_TRUE(sim.physics().walls);
  EXPECT_TRUE(sim.run_until_rest(1e-4 * 100 * m * 9.81 * d, 1.0));
  double top = 0;
  for (const auto& g : sim.grains()) {
    EXPECT_GT(g.position[0], 0.45 * d);
    EXPECT_LT(g.position[0], width - 0.45 * d);
    EXPECT_GT(g.position[1], 0.45 * d);
    EXPECT_LT(g.position[1], width - 0.45 * d);
    EXPECT_GT(g.position[2], 0.45 * d);
    top = std::max(top, g.position[2]);
  }
  // Four lattice layers settle lower than they started (the gaps close).
  EXPECT_LT(top, 0.5 * d + 3 * d + 0.05 * d);
  EXPECT_GE(sim.energy().wall_contacts, 25);  // at least the lowest layer stands on the base
}

TEST(SphereBedScene, ResolvedSceneReadsBackToItself) {
  Scene scene = parse_scene_text(kBedScene, "scene.toml");
  talus::io::build_scene(scene);
  const std::string resolved = talus::io::resolved_scene_toml(scene);
  for (const char* line : {"type = \"sphere_bed\"", "name = \"sphere_bed\"", "count = 500", "diameter = 0.002",
                           "across = 8", "spacing = 1.05", "jitter = 0.02", "side_walls = true",
                           "wall_material = \"glass\"", "seed = 1"})
    EXPECT_NE(resolved.find(std::string("\n") + line + "\n"), std::string::npos) << line << "\n" << resolved;
  // No key of a column (nor one that depends on such a key) is written.
  for (const char* key : {"cross_section", "side =", "center", "base_z", "height", "cell_size", "removal_fraction"})
    EXPECT_EQ(resolved.find(key), std::string::npos) << key << "\n" << resolved;
  const Scene again = parse_scene_text(resolved, "resolved.toml");
  const std::string again_text = talus::io::resolved_scene_toml(again);
  EXPECT_EQ(again_text.substr(again_text.find('\n')), resolved.substr(resolved.find('\n')));

  Scene open = parse_scene_text(replaced(kBedScene, "jitter = 0.02", "jitter = 0.02\nside_walls = false"), "s.toml");
  const std::string open_text = talus::io::resolved_scene_toml(open);
  EXPECT_NE(open_text.find("\nside_walls = false\n"), std::string::npos) << open_text;
  EXPECT_EQ(open_text.find("wall_material"), std::string::npos) << open_text;
}

TEST(SphereBedScene, OverridesFindTheBedByItsDefaultName) {
  const Scene scene = parse_scene_text(kBedScene, "scene.toml", {"generators.sphere_bed.count=64"});
  EXPECT_EQ(scene.generators[0].count, 64);
}

TEST(SphereBedScene, BadValuesNameTheKey) {
  std::string message = error_of(replaced(kBedScene, "count = 500", "count = 0"));
  EXPECT_NE(message.find("scene.toml:20: generators[0].count: 0 is out of range: accepted [1, 2147483647]"),
            std::string::npos)
      << message;
  message = error_of(replaced(kBedScene, "diameter = 0.002", "diameter = -0.002"));
  EXPECT_NE(message.find("scene.toml:21: generators[0].diameter: -0.002 m is out of range: accepted (0, inf) m"),
            std::string::npos)
      << message;
  message = error_of(replaced(kBedScene, "count = 500", "count = 50.5"));
  EXPECT_NE(message.find("generators[0].count: expected an integer, got floating-point"), std::string::npos)
      << message;
  message = error_of(replaced(kBedScene, "jitter = 0.02", "jitter = 0.02\nside_walls = \"yes\""));
  EXPECT_NE(message.find("generators[0].side_walls: expected true or false, got string"), std::string::npos)
      << message;
  message = error_of(replaced(kBedScene, "count = 500\n", ""));
  EXPECT_NE(message.find("scene.toml:18: generators[0].count: missing required key 'count' (an integer), needed "
                         "where type is sphere_bed"),
            std::string::npos)
      << message;
  // Two spheres jittered towards each other would start overlapping.
  message = error_of(replaced(kBedScene, "jitter = 0.02", "jitter = 0.03"));
  EXPECT_NE(message.find("generators[0].spacing: impossible geometry: spacing 1.05 must be at least 1 + 2 jitter = "
                         "1.06"),
            std::string::npos)
      << message;
  message = error_of(replaced(kBedScene, "jitter = 0.02", "jitter = 0.02\nwall_material = \"glas\""));
  EXPECT_NE(message.find("generators[0].wall_material: no material called \"glas\" (did you mean \"glass\"?)"),
            std::string::npos)
      << message;
}

TEST(SphereBedScene, UnknownKeySuggestsTheNearest) {
  const std::string message = error_of(replaced(kBedScene, "diameter = 0.002", "diamter = 0.002"));
  EXPECT_NE(message.find("scene.toml:21: generators[0].diamter: unknown key (did you mean 'diameter'?)"),
            std::string::npos)
      << message;
}

TEST(SphereBedScene, KeysOfTheOtherTypeAreRefused) {
  // A column's key on a bed, also one that depends on a column's key.
  std::string message = error_of(replaced(kBedScene, "jitter = 0.02", "jitter = 0.02\ncell_size = 0.002"));
  EXPECT_NE(message.find("scene.toml:25: generators[0].cell_size: applies only where type is column, and here it "
                         "is \"sphere_bed\": for \"sphere_bed\" give count, diameter, across, spacing, jitter, "
                         "side_walls"),
            std::string::npos)
      << message;
  message = error_of(replaced(kBedScene, "jitter = 0.02", "jitter = 0.02\nside = 0.05"));
  EXPECT_NE(message.find("generators[0].side: applies only where type is column, and here it is \"sphere_bed\""),
            std::string::npos)
      << message;
  EXPECT_EQ(error_count(replaced(kBedScene, "jitter = 0.02", "jitter = 0.02\nside = 0.05")), 1u);
  message = error_of(replaced(kBedScene, "jitter = 0.02", "jitter = 0.02\nside_walls = false\nwall_material = \"glass\""));
  EXPECT_NE(message.find("generators[0].wall_material: applies only where side_walls is true, and here it is "
                         "\"false\""),
            std::string::npos)
      << message;

  // A bed's key on a column.
  const std::string column = replaced(kBedScene, R"(type = "sphere_bed"
count = 500
diameter = 0.002
across = 8
spacing = 1.05
jitter = 0.02)",
                                      R"(type = "column"
cross_section = "square"
side = 0.01
height = 0.01
cell_size = 0.002
count = 500)");
  message = error_of(column);
  EXPECT_NE(message.find("scene.toml:24: generators[0].count: applies only where type is sphere_bed, fill, and here it is "
                         "\"column\": for \"column\" give cross_section, center, base_z, height, cell_size, "
                         "sphero_radius, removal_fraction"),
            std::string::npos)
      << message;
  EXPECT_EQ(error_count(column), 1u);
  // A misspelt type is one error, not one per key that depends on it.
  message = error_of(replaced(kBedScene, "type = \"sphere_bed\"", "type = \"sphere_bad\""));
  EXPECT_NE(message.find("generators[0].type: \"sphere_bad\" is not accepted (did you mean \"sphere_bed\"?)"),
            std::string::npos)
      << message;
  EXPECT_EQ(error_count(replaced(kBedScene, "type = \"sphere_bed\"", "type = \"sphere_bad\"")), 1u);
}

TEST(SphereBedScene, BedBehindAWallOfTheSceneIsRefused) {
  Scene scene = parse_scene_text(replaced(kBedScene, "name = \"base\"", "name = \"base\"\npoint = [0, 0, 0.005]"),
                                 "scene.toml");
  try {
    talus::io::build_scene(scene);
    FAIL() << "no error";
  } catch (const SceneError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("scene.toml:16: walls[0].point: 128 spheres of sphere bed \"sphere_bed\" start with their "
                           "centre behind wall \"base\""),
              std::string::npos)
        << message;
  }
}

// configs/bench/sphere_bed_*.toml: 1e4, 1e5 and 1e6 spheres of 2 mm, 28
// layers each, inside a domain that holds the lattice.
TEST(SphereBedScene, ShippedBenchBedsStateTheirSize) {
  for (const auto& [name, count] : std::vector<std::pair<std::string, std::int64_t>>{
           {"sphere_bed_1e4", 10000}, {"sphere_bed_1e5", 100000}, {"sphere_bed_1e6", 1000000}}) {
    const Scene scene =
        talus::io::parse_scene_file(std::string(TALUS_SOURCE_DIR) + "/configs/bench/" + name + ".toml");
    ASSERT_EQ(scene.generators.size(), 1u) << name;
    const auto& g = scene.generators[0];
    EXPECT_EQ(g.type, GeneratorType::SphereBed) << name;
    EXPECT_EQ(g.count, count) << name;
    EXPECT_DOUBLE_EQ(g.diameter, 0.002) << name;
    EXPECT_TRUE(g.side_walls) << name;
    const std::int64_t per_layer = g.across * g.across;
    ASSERT_TRUE(g.count) << name;
    EXPECT_EQ((*g.count + per_layer - 1) / per_layer, 28) << name;
    const double a = g.spacing * g.diameter;
    const double width = static_cast<double>(g.across) * a, top = 28 * a;
    ASSERT_TRUE(scene.domain.lo && scene.domain.hi) << name;
    for (int k = 0; k < 3; ++k) EXPECT_LT((*scene.domain.lo)[k], 0.0) << name;
    EXPECT_GT((*scene.domain.hi)[0], width) << name;
    EXPECT_GT((*scene.domain.hi)[1], width) << name;
    EXPECT_GT((*scene.domain.hi)[2], top) << name;
    EXPECT_EQ(scene.simulation.end, talus::io::EndCondition::Rest) << name;
  }
}

}  // namespace
