// Sweep files: the grid's expansion (order, ids, overrides, seeds), the
// manifest's round trip and run states, the Slurm scripts' time limits.
#include "test_paths.hpp"
#include "work_files.hpp"
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/slurm_script.hpp"
#include "io/sweep.hpp"

namespace {

namespace fs = std::filesystem;
using talus::io::RunState;

using talus::test::read_file;
using talus::test::work_dir;
using talus::test::write_file;

const std::string kScene = std::string(TALUS_SOURCE_DIR) + "/configs/default.toml";

TEST(SweepFile, ExpandsEachSeriesGridWithTheLastAxisFastestAndSeedsInnermost) {
  const fs::path file = write_file("grid.toml", "[[series]]\nname = \"sq\"\nscene = \"" + kScene +
                                                    "\"\nset = [\"simulation.duration=0.1\"]\nseeds = [1, 2]\n"
                                                    "[[series.axis]]\nkey = \"materials.grain.friction\"\n"
                                                    "label = \"mu\"\nvalues = [0.1, 0.4]\n"
                                                    "[[series.axis]]\nkey = \"generators.column.height\"\n"
                                                    "values = [0.01, 0.075]\n"
                                                    "[[series]]\nname = \"end\"\nscene = \"" + kScene +
                                                    "\"\n[[series.axis]]\nkey = \"simulation.end\"\n"
                                                    "values = [\"rest\"]\n");
  const talus::io::SweepFile sweep = talus::io::read_sweep_file(file.string());
  const std::vector<talus::io::SweepRun> runs = talus::io::expand_sweep(sweep);
  ASSERT_EQ(runs.size(), 2u * 2u * 2u + 1u);
  const char* ids[] = {"sq_mu0.1_height0.01_seed1",  "sq_mu0.1_height0.01_seed2",  "sq_mu0.1_height0.075_seed1",
                       "sq_mu0.1_height0.075_seed2", "sq_mu0.4_height0.01_seed1",  "sq_mu0.4_height0.01_seed2",
                       "sq_mu0.4_height0.075_seed1", "sq_mu0.4_height0.075_seed2", "end_endrest"};
  for (std::size_t k = 0; k < runs.size(); ++k) EXPECT_EQ(runs[k].id, ids[k]) << k;
  EXPECT_EQ(runs[6].overrides, (std::vector<std::string>{"simulation.duration=0.1", "materials.grain.friction=0.4",
                                                         "generators.column.height=0.075", "simulation.seed=1"}));
  // A string value is passed on as TOML text.
  EXPECT_EQ(runs[8].overrides, (std::vector<std::string>{"simulation.end=\"rest\""}));
  EXPECT_EQ(runs[8].series, "end");
  EXPECT_EQ(runs[0].scene_path, kScene);
}

TEST(SweepFile, SceneIsRelativeToTheSweepFile) {
  fs::create_directories(work_dir() / "sweeps");
  const fs::path file = write_file("sweeps/rel.toml", "[[series]]\nname = \"a\"\nscene = \"../scene.toml\"\n");
  write_file("scene.toml", read_file(kScene));
  const talus::io::SweepFile sweep = talus::io::read_sweep_file(file.string());
  const auto runs = talus::io::expand_sweep(sweep);
  ASSERT_EQ(runs.size(), 1u);
  EXPECT_EQ(runs[0].id, "a");
  EXPECT_TRUE(fs::equivalent(runs[0].scene_path, work_dir() / "scene.toml"));
}

TEST(SweepFile, RefusesWhatItCannotUseNamingTheLineAndTheKey) {
  struct Case {
    std::string text, message;
  };
  const std::string head = "[[series]]\nname = \"a\"\nscene = \"" + kScene + "\"\n";
  const Case cases[] = {
      {"serie = 1\n", "line 1: unknown key 'serie' in the sweep file (did you mean 'series'?)"},
      {head + "sets = [\"a=1\"]\n", "line 4: unknown key 'sets' in [[series]] 1 (did you mean 'set'?)"},
      {head + "set = [\"nothing\"]\n", "line 4: 'set' entry 1 must be a string \"key=value\""},
      {head + "seeds = [-1]\n", "line 4: 'seeds' must hold whole numbers"},
      {head + "[[series.axis]]\nkey = \"a.b\"\nvalues = []\n", "line 6: 'values' must be a non-empty array"},
      {head + "[[series.axis]]\nkey = \"a.b\"\nvalues = [1]\n[[series.axis]]\nkey = \"c.b\"\nvalues = [2]\n",
       "line 7: two axes of series 'a' have the label 'b'"},
      {head + "[[series.axis]]\nkey = \"a.b\"\nvalues = [1, 1]\n", "two runs would have the id 'a_b1'"},
      {head + head, "two series are named 'a'"},
      {"[[series]]\nname = \"a b\"\nscene = \"x\"\n", "line 2: series name 'a b' may hold only letters"},
      {"[[series]\n", "line 1: not valid TOML"},
  };
  for (const Case& c : cases) {
    const fs::path file = write_file("bad.toml", c.text);
    try {
      talus::io::read_sweep_file(file.string());
      ADD_FAILURE() << "accepted:\n" << c.text;
    } catch (const talus::io::SweepError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(file.string(), 0), 0u) << what;
      EXPECT_NE(what.find(c.message), std::string::npos) << what;
    }
  }
}

TEST(SweepManifest, RoundTripsAndFollowsTheStateFiles) {
  const std::string dir = (work_dir() / "manifest").string();
  fs::create_directories(dir);
  std::vector<talus::io::ManifestEntry> entries(2);
  entries[0].id = "a_H0.1";
  entries[0].series = "a";
  entries[0].grains = 25000;
  entries[0].steps = 1100000;
  entries[0].predicted_seconds = 960.5;
  entries[0].scene_hash = "0123456789abcdef";
  entries[0].overrides = {"generators.column.height=0.1", "simulation.end=\"rest\""};
  entries[1].id = "a_H0.2";
  entries[1].series = "a";
  entries[1].reason = "a reason\twith a tab";
  talus::io::write_manifest(dir, entries);
  const auto back = talus::io::read_manifest(dir);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].id, "a_H0.1");
  EXPECT_EQ(back[0].grains, 25000);
  EXPECT_EQ(back[0].steps, 1100000);
  EXPECT_DOUBLE_EQ(back[0].predicted_seconds, 960.5);
  EXPECT_EQ(back[0].overrides, entries[0].overrides);
  EXPECT_DOUBLE_EQ(back[1].predicted_seconds, -1.0);
  EXPECT_EQ(back[1].reason, "a reason with a tab");

  talus::io::write_run_state(dir, "a_H0.2", RunState::Failed, "talus run: the run failed: capacity\nexceeded");
  const auto refreshed = talus::io::refresh_manifest(dir);
  EXPECT_EQ(refreshed[0].state, RunState::Pending);
  EXPECT_EQ(refreshed[1].state, RunState::Failed);
  EXPECT_EQ(refreshed[1].reason, "talus run: the run failed: capacity exceeded");
  EXPECT_EQ(talus::io::state_counts(refreshed), "2 runs: 1 pending, 1 failed");

  std::ofstream(talus::io::manifest_path(dir), std::ios::app) << "a\tb\n";
  try {
    talus::io::read_manifest(dir);
    ADD_FAILURE() << "a short line was accepted";
  } catch (const talus::io::SweepError& e) {
    EXPECT_NE(std::string(e.what()).find("manifest.tsv line 4: 2 fields, the manifest has 9"), std::string::npos)
        << e.what();
  }
}

TEST(SlurmScript, TimeLimitsInEverySbatchForm) {
  EXPECT_EQ(talus::io::slurm_time_seconds("90"), 5400);
  EXPECT_EQ(talus::io::slurm_time_seconds("10:30"), 630);
  EXPECT_EQ(talus::io::slurm_time_seconds("24:00:00"), 86400);
  EXPECT_EQ(talus::io::slurm_time_seconds("2-12"), 2 * 86400 + 12 * 3600);
  EXPECT_EQ(talus::io::slurm_time_seconds("1-00:30"), 86400 + 1800);
  EXPECT_EQ(talus::io::slurm_time_seconds("1-00:00:05"), 86405);
  for (const char* bad : {"", "1h", "1:2:3:4", "-5", "a-1"}) EXPECT_THROW(talus::io::slurm_time_seconds(bad), std::invalid_argument) << bad;
}

TEST(SlurmScript, TheArrayCoversTheManifestAndStopsInsideTheLimit) {
  const std::string dir = (work_dir() / "slurm_sweep").string();
  fs::create_directories(dir);
  talus::io::SlurmOptions o;
  o.talus = "/opt/talus/bin/talus";
  o.time = "02:00:00";
  o.gpus_per_task = 1;
  o.partition = "gpu";
  o.margin_seconds = 600;
  const std::string message = talus::io::write_slurm_scripts(dir, 14, o);
  const std::string runs = read_file(fs::path(dir) / "slurm/runs.sbatch");
  for (const char* line : {"#SBATCH --array=0-13\n", "#SBATCH --time=02:00:00\n", "#SBATCH --gpus-per-task=1\n",
                           "#SBATCH --partition=gpu\n", "#SBATCH --requeue\n", "margin=600\n", "left=7200\n",
                           "sweep task \"$dir\" --index \"$SLURM_ARRAY_TASK_ID\" --stop-after \"$stop_after\"\n",
                           "scontrol requeue"})
    EXPECT_NE(runs.find(line), std::string::npos) << line << "\n" << runs;
  const std::string submit = read_file(fs::path(dir) / "slurm/submit.sh");
  EXPECT_NE(submit.find("--dependency=afterany:"), std::string::npos) << submit;
  EXPECT_NE(read_file(fs::path(dir) / "slurm/report.sbatch").find(" report "), std::string::npos);
  EXPECT_NE(message.find("submit.sh"), std::string::npos);
  o.time = "15:00";
  EXPECT_THROW(talus::io::write_slurm_scripts(dir, 14, o), std::invalid_argument);
}

}  // namespace
