// Scene parser: every class of bad scene gives its own message with file,
// line and key; overrides land in the resolved scene; the resolved scene
// reads back to itself.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/scene_parser.hpp"

namespace {

using talus::io::parse_recorded_scene_text;
using talus::io::parse_scene_text;
using talus::io::Scene;
using talus::io::SceneError;

const char* kSphereScene = R"(
[simulation]
dt = "auto"
end = "duration"
duration = 0.01

[[materials]]
name = "glass"
density = 2500
normal_stiffness = 1e5
restitution = 0.5
friction = 0.3

[[walls]]
name = "base"
material = "glass"

[[grains]]
shape = "sphere"
radius = 0.001
position = [0, 0, 0.002]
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

TEST(SceneParser, ReadsAValidSceneWithDefaults) {
  const auto scene = parse_scene_text(kSphereScene, "scene.toml");
  ASSERT_EQ(scene.materials.size(), 1u);
  EXPECT_DOUBLE_EQ(scene.materials[0].density, 2500.0);
  EXPECT_DOUBLE_EQ(scene.materials[0].tangential_stiffness, 0.5e5);  // derived: Kn / 2
  EXPECT_FALSE(scene.simulation.dt.has_value());                     // "auto"
  EXPECT_DOUBLE_EQ(scene.simulation.safety_factor, 0.05);
  EXPECT_DOUBLE_EQ(scene.gravity[2], -9.81);
  ASSERT_EQ(scene.walls.size(), 1u);
  EXPECT_DOUBLE_EQ(scene.walls[0].normal[2], 1.0);
  ASSERT_EQ(scene.grains.size(), 1u);
  EXPECT_DOUBLE_EQ(scene.grains[0].orientation[0], 1.0);
  EXPECT_DOUBLE_EQ(scene.output.series_interval, 0.001);  // derived: frame_interval / 10
}

TEST(SceneParser, UnknownKeySuggestsTheNearest) {
  std::string text = kSphereScene;
  text.replace(text.find("friction = 0.3"), 14, "frictoin = 0.3");
  const std::string message = error_of(text);
  EXPECT_NE(message.find("scene.toml:12: materials[0].frictoin: unknown key (did you mean 'friction'?)"),
            std::string::npos)
      << message;
}

// `simulation.precision` was removed (the state is double): a scene that
// sets it is told so and how to fix it; a scene recorded by an earlier talus
// with it is still read (talus analyze of an older run).
TEST(SceneParser, RemovedPrecisionKeyIsNamedAndRecordedScenesStillRead) {
  std::string text = kSphereScene;
  text.insert(text.find("duration = 0.01") + 15, "\nprecision = \"double\"");
  const std::string message = error_of(text);
  EXPECT_NE(message.find("scene.toml:6: simulation.precision: this key was removed (talus computes in double "
                         "precision only): delete it"),
            std::string::npos)
      << message;
  EXPECT_NE(error_of(kSphereScene, {"simulation.precision=double"}).find("simulation.precision: this key was removed"),
            std::string::npos);
  const Scene recorded = parse_recorded_scene_text(text, "run.h5 (resolved scene)");
  EXPECT_EQ(recorded.grains.size(), parse_scene_text(kSphereScene, "scene.toml").grains.size());
}

TEST(SceneParser, UnknownTopLevelTableSuggestsTheNearest) {
  const std::string message = error_of(std::string(kSphereScene) + "\n[outptu]\nframe_interval = 0.1\n");
  EXPECT_NE(message.find("outptu: unknown key (did you mean 'output'?)"), std::string::npos) << message;
}

// Found by tests/fuzz/run_fuzz.sh (corpus: control_character_in_key.toml):
// a control character where a key starts is invalid TOML, refused with its line.
TEST(SceneParser, AControlCharacterWhereAKeyStartsIsRefusedWithItsLine) {
  const std::string message = error_of(std::string(kSphereScene) + "\n\x13\x00 = 1\n");
  EXPECT_NE(message.find("not valid TOML"), std::string::npos) << message;
  EXPECT_NE(message.find("scene.toml:"), std::string::npos) << message;
}

// Found by tests/fuzz/run_fuzz.sh (corpus: non_ascii_value.toml): toml++ 3.3
// reaches undefined behaviour on some bytes outside ASCII where a value
// starts; TOML allows them only in strings and comments, so they are refused
// there before toml++ sees them, and accepted in strings and comments.
TEST(SceneParser, CharactersOutsideAsciiOnlyInStringsAndComments) {
  const std::string bare = error_of(std::string(kSphereScene) + "\n[output]\nframe_interval = \xcf\xbd\n");
  EXPECT_NE(bare.find("scene.toml:25: not valid TOML: a character outside ASCII at column 18"), std::string::npos)
      << bare;
  std::string quoted = std::string(kSphereScene);
  quoted.replace(quoted.find("name = \"base\""), 13, "name = \"base \xc2\xb5\" # \xc3\xa9t\xc3\xa9 '\"");
  EXPECT_EQ(error_of(quoted), "") << "a name in quotes and a comment may hold them";
  // A --set value outside ASCII is a plain word, as any word that is no TOML value.
  EXPECT_EQ(error_of(kSphereScene, {"materials.glass.name=\xcf\xbd"}).find("outside ASCII"), std::string::npos);
}

// Found by fuzzing: a quote where no string may start (after a digit)
// opened a string for the check but not for toml++, which then met the bytes
// outside ASCII in code (undefined behaviour inside toml++ 3.3). Only a quote
// where TOML lets a string start hides what follows.
TEST(SceneParser, AQuoteWhereNoStringMayStartHidesNothing) {
  std::string text = std::string(kSphereScene);
  const std::string bad("name = \"base\"\nnormal = [0.0, 0'''\0\0\0\xd0\xa9", 38);
  text.replace(text.find("name = \"base\""), 13, bad);
  const std::string message = error_of(text);
  EXPECT_NE(message.find("a character outside ASCII"), std::string::npos) << message;
  // A multi-line literal string where a value starts still holds them,
  std::string quoted = std::string(kSphereScene);
  quoted.replace(quoted.find("name = \"base\""), 13, "name = '''base \xd0\xa9'''");
  EXPECT_EQ(error_of(quoted), "");
  // and so does a quoted key at a line's start.
  std::string key = std::string(kSphereScene);
  key.replace(key.find("name = \"base\""), 13, "name = \"base\"\n\"n\xd0\xa9\" = 1");
  EXPECT_EQ(error_of(key).find("outside ASCII"), std::string::npos) << error_of(key);
}

TEST(SceneParser, WrongTypeNamesWhatIsAccepted) {
  std::string text = kSphereScene;
  text.replace(text.find("density = 2500"), 14, "density = \"heavy\"");
  const std::string message = error_of(text);
  EXPECT_NE(message.find("scene.toml:9: materials[0].density: expected a number, got string"), std::string::npos)
      << message;
}

TEST(SceneParser, OutOfRangeGivesTheAcceptedRange) {
  std::string text = kSphereScene;
  text.replace(text.find("restitution = 0.5"), 17, "restitution = 1.5");
  const std::string message = error_of(text);
  EXPECT_NE(message.find("scene.toml:11: materials[0].restitution: 1.5 is out of range: accepted (0, 1]"),
            std::string::npos)
      << message;
}

TEST(SceneParser, MisspeltChoiceIsNotADefault) {
  std::string text = kSphereScene;
  text.replace(text.find("end = \"duration\""), 16, "end = \"durations\"");
  const std::string message = error_of(text);
  EXPECT_NE(message.find("simulation.end: \"durations\" is not accepted (did you mean \"duration\"?)"),
            std::string::npos)
      << message;
}

TEST(SceneParser, MissingRequiredKeyIsNamed) {
  std::string text = kSphereScene;
  text.replace(text.find("duration = 0.01"), 15, "");
  const std::string message = error_of(text);
  EXPECT_NE(message.find("simulation.duration: missing required key 'duration'"), std::string::npos) << message;
}

TEST(SceneParser, KeyOfAnotherKindIsRefused) {
  std::string text = kSphereScene;
  text.replace(text.find("radius = 0.001"), 14, "radius = 0.001\nsize = [1, 1, 1]");
  const std::string message = error_of(text);
  EXPECT_NE(message.find("grains[0].size: applies only where shape is box"), std::string::npos) << message;
}

TEST(SceneParser, BothDampingFormsAreRefused) {
  std::string text = kSphereScene;
  text.replace(text.find("restitution = 0.5"), 17, "restitution = 0.5\ndamping_ratio = 0.1");
  const std::string message = error_of(text);
  EXPECT_NE(message.find("give exactly one of 'restitution'"), std::string::npos) << message;
}

TEST(SceneParser, MaterialReferenceMustExist) {
  std::string text = kSphereScene;
  text.replace(text.rfind("material = \"glass\""), 18, "material = \"glas\"");
  const std::string message = error_of(text);
  EXPECT_NE(message.find("no material called \"glas\" (did you mean \"glass\"?)"), std::string::npos) << message;
}

TEST(SceneParser, GrainInsideAWallIsRefused) {
  std::string text = kSphereScene;
  text.replace(text.find("position = [0, 0, 0.002]"), 24, "position = [0, 0, 0.0005]");
  const std::string message = error_of(text);
  EXPECT_NE(message.find("m inside wall \"base\""), std::string::npos) << message;
}

TEST(SceneParser, ImpossibleColumnGeometryIsRefused) {
  const std::string column = std::string(kSphereScene) + R"(
[[generators]]
type = "column"
cross_section = "square"
side = 0.05
height = 0.05
cell_size = 0.002
sphero_radius = 0.0015
material = "glass"
)";
  const std::string message = error_of(column);
  EXPECT_NE(message.find("generators[0].sphero_radius: impossible geometry: sphero_radius 0.0015 m must be less than "
                         "cell_size / 2 = 0.001 m"),
            std::string::npos)
      << message;
  const std::string wide = error_of(column, {"generators.column.sphero_radius=0.0002", "generators[0].side=0.001"});
  EXPECT_NE(wide.find("cell_size 0.002 m must be smaller than the cross-section's smallest dimension 0.001 m"),
            std::string::npos)
      << wide;
}

TEST(SceneParser, NonConvexPolygonIsRefused) {
  const std::string polygon = std::string(kSphereScene) + R"(
[[generators]]
type = "column"
cross_section = "polygon"
vertices = [[0, 0], [0.05, 0], [0.01, 0.01], [0, 0.05]]
height = 0.05
cell_size = 0.002
material = "glass"
)";
  EXPECT_NE(error_of(polygon).find("the polygon must be convex"), std::string::npos) << error_of(polygon);
}

TEST(SceneParser, InvalidTomlNamesTheLine) {
  const std::string message = error_of("[simulation]\ndt = = 3\n");
  EXPECT_NE(message.find("scene.toml:2"), std::string::npos) << message;
  EXPECT_NE(message.find("not valid TOML"), std::string::npos) << message;
}

TEST(SceneParser, ReportsEveryErrorAtOnce) {
  std::string text = kSphereScene;
  text.replace(text.find("friction = 0.3"), 14, "frictoin = 0.3");
  text.replace(text.find("density = 2500"), 14, "density = -1");
  try {
    parse_scene_text(text, "scene.toml");
    FAIL() << "no error";
  } catch (const SceneError& error) {
    // unknown key, out-of-range density, and the missing friction it hides
    EXPECT_EQ(error.messages().size(), 3u) << error.what();
  }
}

TEST(SceneOverrides, LandInTheScene) {
  const auto scene = parse_scene_text(kSphereScene, "scene.toml",
                                      {"materials.glass.friction=0.45", "simulation.dt=1e-6", "gravity=[0, 0, -9.8]",
                                       "materials[0].restitution=0.25", "output.frame_interval=0.002"});
  EXPECT_DOUBLE_EQ(scene.materials[0].friction, 0.45);
  EXPECT_DOUBLE_EQ(*scene.simulation.dt, 1e-6);
  EXPECT_DOUBLE_EQ(scene.gravity[2], -9.8);
  EXPECT_DOUBLE_EQ(*scene.materials[0].restitution, 0.25);
  EXPECT_DOUBLE_EQ(scene.output.frame_interval, 0.002);
  const auto restful = parse_scene_text(kSphereScene, "scene.toml", {"simulation.end=rest", "simulation.duration=", "simulation.dt=auto"});
  EXPECT_EQ(restful.simulation.end, talus::io::EndCondition::Rest);
  EXPECT_FALSE(restful.simulation.dt.has_value());
}

TEST(SceneOverrides, AreCheckedLikeTheFile) {
  EXPECT_NE(error_of(kSphereScene, {"materials.glass.frictoin=0.45"}).find("did you mean 'friction'?"),
            std::string::npos);
  EXPECT_NE(error_of(kSphereScene, {"materials.glass.friction=-1"}).find("--set materials.glass.friction=-1"),
            std::string::npos)
      << error_of(kSphereScene, {"materials.glass.friction=-1"});
  EXPECT_NE(error_of(kSphereScene, {"materials.sand.friction=0.4"}).find("no element 'sand' in materials"),
            std::string::npos);
  EXPECT_NE(error_of(kSphereScene, {"simulation.dt"}).find("an override is written path.key=value"),
            std::string::npos);
  EXPECT_NE(error_of(kSphereScene, {"simulation.dt=fast"}).find("expected a number or \"auto\", got string"),
            std::string::npos);
}

TEST(ResolvedScene, ReadsBackToItself) {
  const auto scene =
      parse_scene_text(kSphereScene, "scene.toml", {"materials.glass.friction=0.45", "simulation.dt=1.25e-7"});
  const std::string resolved = talus::io::resolved_scene_toml(scene);
  EXPECT_NE(resolved.find("friction = 0.45"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("dt = 1.25e-7"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("tangential_stiffness = 50000.0"), std::string::npos) << resolved;
  EXPECT_NE(resolved.find("safety_factor = 0.05"), std::string::npos) << resolved;
  const auto again = parse_scene_text(resolved, "resolved.toml");
  const std::string again_text = talus::io::resolved_scene_toml(again);
  EXPECT_EQ(again_text.substr(again_text.find('\n')), resolved.substr(resolved.find('\n')));
}

// A normal, axis or quaternion that is not unit is normalised when read; read
// again, the normalised one must stay the same bits (found by the fuzzer: a
// normal [0.5, 0, 1] came back 1 ulp off).
TEST(ResolvedScene, ANormalisedDirectionReadsBackToTheSameBits) {
  std::string text = kSphereScene;
  text.replace(text.find("name = \"base\""), 13, "name = \"base\"\nnormal = [0.5, 0.0, 1.0]");
  text += "orientation = [0.9995, 0.0, 0.0, 0.0]\n";
  const auto scene = parse_scene_text(text, "scene.toml");
  EXPECT_DOUBLE_EQ(scene.walls[0].normal[0], 0.5 / std::sqrt(1.25));
  EXPECT_DOUBLE_EQ(scene.grains[0].orientation[0], 1.0);
  const std::string resolved = talus::io::resolved_scene_toml(scene);
  const auto again = parse_scene_text(resolved, "resolved.toml");
  EXPECT_EQ(again.walls[0].normal, scene.walls[0].normal);
  EXPECT_EQ(again.grains[0].orientation, scene.grains[0].orientation);
  const std::string again_text = talus::io::resolved_scene_toml(again);
  EXPECT_EQ(talus::io::scene_difference(resolved, again_text, "resolved", "read back"), "");
}

// The periodic axes are written out and read back as given.
TEST(ResolvedScene, PeriodicAxesReadBack) {
  const std::string text =
      std::string(kSphereScene) + "\n[domain]\nlo = [-0.1, -0.1, -0.01]\nhi = [0.1, 0.1, 0.1]\nperiodic = [\"y\", \"x\"]\n";
  const auto scene = parse_scene_text(text, "scene.toml");
  EXPECT_EQ(scene.domain.periodic, (std::vector<std::string>{"y", "x"}));
  const std::string resolved = talus::io::resolved_scene_toml(scene);
  EXPECT_NE(resolved.find("periodic = [\"y\", \"x\"]"), std::string::npos) << resolved;
  const auto again = parse_scene_text(resolved, "resolved.toml");
  EXPECT_EQ(again.domain.periodic, scene.domain.periodic);
  EXPECT_EQ(talus::io::scene_difference(resolved, talus::io::resolved_scene_toml(again), "resolved", "read back"), "");
  // A scene without them resolves as before the key existed (its
  // checkpoints resume): no periodic line, which reads back to none.
  const auto plain = parse_scene_text(kSphereScene, "scene.toml");
  const std::string plain_text = talus::io::resolved_scene_toml(plain);
  EXPECT_EQ(plain_text.find("periodic"), std::string::npos) << plain_text;
  EXPECT_TRUE(parse_scene_text(plain_text, "resolved.toml").domain.periodic.empty());
}

// A wall's schedule: segments in turn, read and written back as given; a
// schedule beside a single motion, segments out of order or overlapping,
// and a velocity list of the wrong length are refused, each naming its key.
TEST(SceneParser, AWallScheduleReadsBackAndItsMistakesAreNamed) {
  const auto with = [](const std::string& keys) {
    std::string text = kSphereScene;
    text.replace(text.find("name = \"base\""), 13, "name = \"base\"\n" + keys);
    return text;
  };
  const std::string two = "schedule = [[0.0, 0.1], [0.2, 0.25]]\nschedule_velocity = [[0, 0, 0.01], [0, 0, -0.02]]";
  const auto scene = parse_scene_text(with(two), "scene.toml");
  ASSERT_TRUE(scene.walls[0].schedule.has_value());
  ASSERT_EQ(scene.walls[0].schedule->size(), 2u);
  EXPECT_EQ((*scene.walls[0].schedule)[1][0], 0.2);
  EXPECT_EQ((*scene.walls[0].schedule_velocity)[1][2], -0.02);
  EXPECT_FALSE(scene.walls[0].schedule_angular_velocity.has_value());
  EXPECT_TRUE(scene.walls[0].moves());
  const std::string resolved = talus::io::resolved_scene_toml(scene);
  EXPECT_NE(resolved.find("schedule = [[0.0, 0.1], [0.2, 0.25]]"), std::string::npos) << resolved;
  const auto again = parse_scene_text(resolved, "resolved.toml");
  EXPECT_EQ(talus::io::scene_difference(resolved, talus::io::resolved_scene_toml(again), "resolved", "read back"), "");
  // Without one the resolved scene has no schedule line (older checkpoints resume).
  EXPECT_EQ(talus::io::resolved_scene_toml(parse_scene_text(kSphereScene, "scene.toml")).find("schedule"),
            std::string::npos);

  EXPECT_NE(error_of(with(two + "\nvelocity = [0.1, 0, 0]")).find("walls[0].schedule: give either a schedule or one motion"),
            std::string::npos);
  EXPECT_NE(error_of(with("schedule = [[0.0, 0.2], [0.1, 0.3]]\nschedule_velocity = [[0, 0, 1], [0, 0, 1]]"))
                .find("segment 1 starts at 0.1 s, before the end of segment 0 (0.2 s)"),
            std::string::npos);
  EXPECT_NE(error_of(with("schedule = [[0.3, 0.2]]\nschedule_velocity = [[0, 0, 1]]"))
                .find("segment 0 is [0.3, 0.2] s: its stop must be after its start"),
            std::string::npos);
  EXPECT_NE(error_of(with("schedule = [[0.0, 0.1], [0.1, 0.2]]\nschedule_velocity = [[0, 0, 1]]"))
                .find("walls[0].schedule_velocity: schedule_velocity has 1 entries for 2 segments"),
            std::string::npos);
  EXPECT_NE(error_of(with("schedule = [[0.0, 0.1]]")).find("a schedule needs schedule_velocity"), std::string::npos);
  EXPECT_NE(error_of(with("schedule_angular_velocity = [[0, 0, 1]]"))
                .find("walls[0].schedule_angular_velocity: a segment velocity needs its segment"),
            std::string::npos);
}

// Every scene shipped under configs/ (sweep files aside) parses and reads
// back to itself.
TEST(ResolvedScene, ShippedConfigsParse) {
  int scenes = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::string(TALUS_SOURCE_DIR) + "/configs")) {
    const std::filesystem::path path = entry.path();
    if (path.extension() != ".toml" || path.parent_path().filename() == "sweeps") continue;
    ++scenes;
    try {
      const auto scene = talus::io::parse_scene_file(path.string());
      const std::string resolved = talus::io::resolved_scene_toml(scene);
      EXPECT_EQ(talus::io::scene_difference(
                    resolved, talus::io::resolved_scene_toml(talus::io::parse_scene_text(resolved, "resolved.toml")),
                    "resolved", "read back"),
                "")
          << path;
    } catch (const std::exception& error) {
      ADD_FAILURE() << path << ": " << error.what();
    }
  }
  EXPECT_GE(scenes, 20);
}

// configs/README.md has a row for every scene and sweep file shipped under
// configs/, named by its path there in backquotes.
TEST(ResolvedScene, ConfigsReadmeNamesEveryShippedFile) {
  const std::filesystem::path configs = std::filesystem::path(TALUS_SOURCE_DIR) / "configs";
  std::ifstream in(configs / "README.md");
  ASSERT_TRUE(in) << "configs/README.md is missing";
  std::ostringstream text;
  text << in.rdbuf();
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(configs)) {
    if (entry.path().extension() != ".toml") continue;
    ++files;
    const std::string name = std::filesystem::relative(entry.path(), configs).generic_string();
    EXPECT_NE(text.str().find("`" + name + "`"), std::string::npos) << "configs/README.md has no row for " << name;
  }
  EXPECT_GE(files, 25);
}

TEST(SceneReference, DocumentMatchesTheKeyTable) {
  std::ifstream in(std::string(TALUS_SOURCE_DIR) + "/io/scene_reference.md");
  ASSERT_TRUE(in) << "io/scene_reference.md is missing";
  std::ostringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), talus::io::scene_reference_markdown())
      << "io/scene_reference.md is out of date: regenerate it with `talus scene-reference > io/scene_reference.md`";
}

}  // namespace
