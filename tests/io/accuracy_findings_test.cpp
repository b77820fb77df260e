// What talus inspect tells of the accuracy-cost study (io/accuracy_findings.hpp):
// for a column scene at a setting the study ran, the next cheaper and dearer
// settings of each knob by their steps to rest, with their run-out changes;
// nothing for a setting the study did not run or a scene without a column;
// a malformed findings file is named with the key.
#include "test_paths.hpp"
#include "work_files.hpp"
#include <gtest/gtest.h>

#include <string>

#include "io/accuracy_findings.hpp"
#include "io/scene_parser.hpp"

namespace {

using talus::test::write_file;

const char* kFindings = R"(scale = "cpu"
column_side = 0.02
column_height = 0.02
cell_size = 0.004
scatter_edge = 15.7
scatter_vertex = 11.3
scatter_height = 12.6
[reference]
kn_ratio = 1e6
safety = 0.035
dt_rule = "min"
restitution = 0.2
sphero = 0.1
d_factor = 1
seeds = 3
steps = 1000000
core_seconds = 200
[[settings]]
name = "safety_0.07"
knob = "safety"
parameter = "safety"
value = 0.07
seeds = 3
steps = 500000
core_seconds = 100
edge_change = -0.5
edge_spread = 18
vertex_change = -11
vertex_spread = 13
height_change = 0.1
height_spread = 0.2
[[settings]]
name = "safety_0.15"
knob = "safety"
parameter = "safety"
value = 0.15
seeds = 3
steps = 250000
core_seconds = 50
edge_change = -6
edge_spread = 4
vertex_change = -0.4
vertex_spread = 12
height_change = -1.3
height_spread = 2.1
)";

// The paper's column material: Kn / (rho g d^2) = 1.02e6 at d = 2 mm.
const char* kColumn = R"(
[simulation]
end = "duration"
duration = 0.01
safety_factor = 0.07
[[materials]]
name = "grain"
density = 2650
normal_stiffness = 1.06e5
restitution = 0.2
friction = 0.4
[[walls]]
material = "grain"
[[generators]]
type = "column"
cross_section = "square"
side = 0.01
height = 0.01
cell_size = 0.002
sphero_radius = 0.0002
material = "grain"
)";

talus::io::AccuracyFindings findings() {
  const auto f = talus::io::read_accuracy_findings(write_file("findings.toml", kFindings).string());
  EXPECT_TRUE(f.has_value());
  return *f;
}

TEST(AccuracyFindings, ASettingTheStudyRanGetsItsCheaperAndDearerNeighbours) {
  const auto scene = talus::io::parse_scene_text(kColumn, "column.toml");
  const std::string lines = talus::io::format_study_neighbours(findings(), scene);
  // safety 0.07: cheaper 0.15 (2x fewer steps), dearer the reference 0.035 (2x more).
  EXPECT_NE(lines.find("safety_factor 0.07: cheaper safety_factor 0.15: 2x fewer steps, R_inf edge -6 +- 4 %, "
                       "vertex -0.4 +- 12 % from the reference; dearer safety_factor 0.035: 2x more steps, R_inf "
                       "the reference's"),
            std::string::npos)
      << lines;
  // The other knobs sit at the reference with no setting of theirs in this file: no line.
  EXPECT_EQ(lines.find("restitution"), std::string::npos) << lines;
  EXPECT_NE(lines.find("run-out scatter over seeds 15.7 % edge, 11.3 % vertex"), std::string::npos) << lines;
}

TEST(AccuracyFindings, NothingForSettingsOrScenesTheStudyDidNotRun) {
  const auto f = findings();
  // A safety factor between the study's values.
  const auto between = talus::io::parse_scene_text(kColumn, "column.toml", {"simulation.safety_factor=0.1"});
  EXPECT_EQ(talus::io::format_study_neighbours(f, between), "");
  // An explicit dt has no safety factor.
  const auto explicit_dt = talus::io::parse_scene_text(kColumn, "column.toml", {"simulation.dt=1e-6"});
  EXPECT_EQ(talus::io::format_study_neighbours(f, explicit_dt), "");
  // No column.
  const auto spheres = talus::io::parse_scene_file(std::string(TALUS_SOURCE_DIR) + "/configs/examples/sphere_pyramid.toml");
  EXPECT_EQ(talus::io::format_study_neighbours(f, spheres), "");
  EXPECT_FALSE(talus::io::read_accuracy_findings((talus::test::work_dir() / "none.toml").string()).has_value());
}

// study.py stability's counts: a neighbour the watchdog stopped is named
// unstable instead of its run-out, and a scene at such a setting is told so.
TEST(AccuracyFindings, ASettingTheWatchdogStoppedIsToldUnstable) {
  std::string text = kFindings;
  const std::string probe_015 = "name = \"safety_0.15\"\nprobed_seeds = 3\nstopped_seeds = 3\nprobe_duration = 0.05\n";
  text.replace(text.find("name = \"safety_0.15\"\n"), std::string("name = \"safety_0.15\"\n").size(), probe_015);
  const std::string probe_007 = "name = \"safety_0.07\"\nprobed_seeds = 3\nstopped_seeds = 1\nprobe_duration = 0.05\n";
  text.replace(text.find("name = \"safety_0.07\"\n"), std::string("name = \"safety_0.07\"\n").size(), probe_007);
  const auto f = talus::io::read_accuracy_findings(write_file("probed_findings.toml", text).string());
  ASSERT_TRUE(f.has_value());
  const auto at_007 = talus::io::parse_scene_text(kColumn, "column.toml");
  const std::string lines = talus::io::format_study_neighbours(*f, at_007);
  EXPECT_NE(lines.find("safety_factor 0.07 (unstable in the study: the watchdog stopped 1 of 3 seeds within 0.05 s): "
                       "cheaper safety_factor 0.15: 2x fewer steps, unstable in the study: the watchdog stopped 3 of "
                       "3 seeds within 0.05 s; dearer safety_factor 0.035: 2x more steps, R_inf the reference's"),
            std::string::npos)
      << lines;
  // Without the probe's keys (the file of ASettingTheStudyRan...), no word of stability.
  EXPECT_EQ(talus::io::format_study_neighbours(findings(), at_007).find("unstable"), std::string::npos);
}

TEST(AccuracyFindings, AMalformedFileIsNamedWithTheKey) {
  std::string text = kFindings;
  text.replace(text.find("steps = 500000"), 14, "steps = \"many\"");
  const std::string path = write_file("bad_findings.toml", text).string();
  try {
    talus::io::read_accuracy_findings(path);
    FAIL() << "accepted";
  } catch (const std::runtime_error& error) {
    EXPECT_NE(std::string(error.what()).find(path + ": settings[0]: steps: expected a number"), std::string::npos)
        << error.what();
  }
}

// The study's committed findings read, and the paper's square column is at
// the study's reference on every knob.
TEST(AccuracyFindings, TheCommittedFindingsCoverThePapersColumn) {
  const auto f = talus::io::read_accuracy_findings(std::string(TALUS_SOURCE_DIR) + "/bench/accuracy/cpu_scale/findings.toml");
  ASSERT_TRUE(f.has_value());
  const auto scene = talus::io::parse_scene_file(std::string(TALUS_SOURCE_DIR) + "/configs/paper/square_5cm.toml");
  const std::string lines = talus::io::format_study_neighbours(*f, scene);
  for (const char* knob : {"Kn / (rho g d^2) 1e+06 (the study's reference)", "safety_factor 0.035 (the study's reference)",
                           "dt_mass lightest (the study's reference)", "restitution 0.2 (the study's reference)",
                           "sphero_radius 0.1 d (the study's reference)"})
    EXPECT_NE(lines.find(knob), std::string::npos) << knob << "\n" << lines;
}

}  // namespace
