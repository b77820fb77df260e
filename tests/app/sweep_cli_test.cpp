// End-to-end tests of `talus sweep`: a sweep file is planned into a
// manifest and run; a sweep stopped mid-run and run again ends with the
// results of an uninterrupted sweep, byte for byte; a failed run is marked
// with its reason and the others go on; bad sweep files and directories are
// refused before anything runs, naming the file, the line and the key.
#include "test_paths.hpp"
#include "work_files.hpp"
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "io/checkpoint.hpp"
#include "io/sweep.hpp"

#ifndef TALUS_BINARY
#error "TALUS_BINARY (the talus executable) must be defined"
#endif

namespace {

namespace fs = std::filesystem;

using talus::test::read_file;
using talus::test::work_dir;
using talus::test::write_file;

struct Result {
  int code = -1;
  std::string output;
};

Result talus(const std::string& arguments) {
  const fs::path log = work_dir() / "last_output.txt";
  const std::string command = std::string("env OMP_PROC_BIND=false '") + TALUS_BINARY + "' " + arguments + " > '" +
                              log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  Result r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = read_file(log);
  return r;
}

// The default scene's coarse column at three heights, briefly.
std::string column_sweep(const std::string& duration) {
  return "description = \"three heights\"\n"
         "[[series]]\n"
         "name = \"square\"\n"
         "scene = \"" + (fs::path(TALUS_SOURCE_DIR) / "configs/default.toml").string() + "\"\n"
         "set = [\"simulation.duration=" + duration + "\"]\n"
         "[[series.axis]]\n"
         "key = \"generators.column.height\"\n"
         "label = \"H\"\n"
         "values = [0.025, 0.05, 0.075]\n";
}

const char* const kIds[] = {"square_H0.025", "square_H0.05", "square_H0.075"};

// The engine blocks of two checkpoints are equal, bit for bit.
void expect_same_engine_state(const fs::path& a, const fs::path& b) {
  const talus::io::Checkpoint ca = talus::io::read_checkpoint(a.string()), cb = talus::io::read_checkpoint(b.string());
  int blocks = 0;
  for (const std::string& name : ca.names()) {
    if (name.rfind("engine.", 0) != 0) continue;
    ++blocks;
    if (ca.is_doubles(name))
      EXPECT_EQ(ca.doubles(name), cb.doubles(name)) << a << " " << name;
    else
      EXPECT_EQ(ca.integers(name), cb.integers(name)) << a << " " << name;
  }
  EXPECT_GT(blocks, 3);
}

TEST(Sweep, RunsEveryPointAndStatusListsThem) {
  const fs::path sweep = write_file("short.toml", column_sweep("0.02"));
  const fs::path out = work_dir() / "short";
  const Result run = talus("sweep run '" + sweep.string() + "' --out '" + out.string() + "' --jobs 2");
  ASSERT_EQ(run.code, 0) << run.output;
  EXPECT_NE(run.output.find("3 runs: 3 done"), std::string::npos) << run.output;
  const std::vector<talus::io::ManifestEntry> entries = talus::io::refresh_manifest(out.string());
  ASSERT_EQ(entries.size(), 3u);
  std::int64_t grains_before = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    const talus::io::ManifestEntry& e = entries[k];
    EXPECT_EQ(e.id, kIds[k]);
    EXPECT_EQ(e.state, talus::io::RunState::Done) << e.reason;
    EXPECT_GT(e.grains, grains_before) << "a taller column has more grains";
    grains_before = e.grains;
    EXPECT_GT(e.steps, 0);
    EXPECT_EQ(e.scene_hash.size(), 16u);
    ASSERT_EQ(e.overrides.size(), 2u);
    EXPECT_EQ(e.overrides[0], "simulation.duration=0.02");
    EXPECT_EQ(e.overrides[1].rfind("generators.column.height=", 0), 0u);
    // Each run has its run file, its checkpoint and its run-out analysis.
    for (const char* file : {"run.h5", "checkpoint.bin", "runout.json", "runout_directions.csv"})
      EXPECT_TRUE(fs::exists(out / "runs" / e.id / file)) << e.id << " " << file;
    EXPECT_TRUE(fs::exists(out / "scenes" / (e.id + ".toml")));
  }
  const Result status = talus("sweep status '" + out.string() + "'");
  ASSERT_EQ(status.code, 0) << status.output;
  for (const char* id : kIds) EXPECT_NE(status.output.find(id), std::string::npos) << status.output;
  // A second call finds nothing to do.
  const Result again = talus("sweep run '" + sweep.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_EQ(again.output.find("start "), std::string::npos) << again.output;

  // The report's table: a row per (run, direction), 8 directions of a square, with the run's id.
  const Result report = talus("report '" + out.string() + "' --no-figures");
  ASSERT_EQ(report.code, 0) << report.output;
  const std::string table = read_file(out / "report" / "runout_directions.csv");
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 1 + 3 * 8) << table;
  for (const char* id : kIds) EXPECT_NE(table.find(std::string(id) + ","), std::string::npos) << id;
  EXPECT_TRUE(fs::exists(out / "report" / "fss.json"));
  // A run directory without a run-out analysis is refused, named.
  const Result bare = talus("report '" + (out / "scenes").string() + "'");
  EXPECT_EQ(bare.code, 2) << bare.output;
  EXPECT_NE(bare.output.find("holds no runout.json"), std::string::npos) << bare.output;
}

TEST(Sweep, AnInterruptedSweepEndsWithTheResultsOfAnUninterruptedOne) {
  const fs::path sweep = write_file("long.toml", column_sweep("0.12"));
  const fs::path whole = work_dir() / "whole", parted = work_dir() / "parted";
  const Result full = talus("sweep run '" + sweep.string() + "' --out '" + whole.string() + "' --jobs 2");
  ASSERT_EQ(full.code, 0) << full.output;

  // The same sweep one run at a time, sent SIGINT once its second run's file is being written: the
  // second run stops with a checkpoint, the third has not started, and the sweep ends at once.
  const fs::path log = work_dir() / "parted_log.txt";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    if (!std::freopen(log.c_str(), "w", stdout) || !std::freopen(log.c_str(), "a", stderr)) _exit(99);
    setenv("OMP_PROC_BIND", "false", 1);
    execl(TALUS_BINARY, TALUS_BINARY, "sweep", "run", sweep.c_str(), "--out", parted.c_str(), "--jobs", "1",
          static_cast<char*>(nullptr));
    _exit(98);
  }
  const auto start = std::chrono::steady_clock::now();
  while (!fs::exists(parted / "runs" / kIds[1] / "run.h5.part") &&
         std::chrono::steady_clock::now() - start < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  kill(child, SIGINT);
  // A sweep that waited for its pending runs would never exit: give it two minutes, then fail.
  const auto signalled = std::chrono::steady_clock::now();
  int wait_status = 0;
  pid_t ended = 0;
  while ((ended = waitpid(child, &wait_status, WNOHANG)) == 0 &&
         std::chrono::steady_clock::now() - signalled < std::chrono::seconds(120))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (ended == 0) {
    kill(child, SIGKILL);
    waitpid(child, &wait_status, 0);
  }
  const std::string parted_log = read_file(log);
  ASSERT_EQ(ended, child) << "the sweep did not exit within 2 minutes of SIGINT\n" << parted_log;
  ASSERT_TRUE(WIFEXITED(wait_status)) << parted_log;
  ASSERT_EQ(WEXITSTATUS(wait_status), 130) << parted_log;
  const std::vector<talus::io::ManifestEntry> stopped = talus::io::refresh_manifest(parted.string());
  ASSERT_EQ(stopped.size(), 3u);
  EXPECT_EQ(stopped[0].state, talus::io::RunState::Done) << parted_log;
  EXPECT_EQ(stopped[1].state, talus::io::RunState::Stopped) << parted_log;
  EXPECT_EQ(stopped[2].state, talus::io::RunState::Pending) << parted_log;
  const Result status = talus("sweep status '" + parted.string() + "'");
  EXPECT_NE(status.output.find("stopped"), std::string::npos) << status.output << parted_log;

  const Result resumed = talus("sweep run '" + sweep.string() + "' --out '" + parted.string() + "' --jobs 2");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_NE(resumed.output.find("resumed"), std::string::npos) << resumed.output;
  for (const char* id : kIds) {
    expect_same_engine_state(whole / "runs" / id / "checkpoint.bin", parted / "runs" / id / "checkpoint.bin");
    EXPECT_EQ(read_file(whole / "runs" / id / "runout_directions.csv"),
              read_file(parted / "runs" / id / "runout_directions.csv"))
        << id;
  }
}

TEST(Sweep, AFailedRunIsMarkedWithItsReasonAndTheOthersGoOn) {
  // Gravity upwards at 100 g: the grains leave the domain's top within 0.01 s and the run fails.
  const fs::path sweep = write_file("failing.toml", column_sweep("0.02") + R"(
[[series]]
name = "launched"
scene = ")" + (fs::path(TALUS_SOURCE_DIR) / "configs/default.toml").string() + R"("
set = ["simulation.duration=0.02", "gravity=[0, 0, 1000]"]
[[series.axis]]
key = "generators.column.height"
values = [0.05]
)");
  const fs::path out = work_dir() / "failing";
  const Result run = talus("sweep run '" + sweep.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(run.code, 1) << run.output;
  const std::vector<talus::io::ManifestEntry> entries = talus::io::refresh_manifest(out.string());
  ASSERT_EQ(entries.size(), 4u);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(entries[k].state, talus::io::RunState::Done) << entries[k].id;
  EXPECT_EQ(entries[3].id, "launched_height0.05");
  EXPECT_EQ(entries[3].state, talus::io::RunState::Failed);
  EXPECT_NE(entries[3].reason.find("talus run: "), std::string::npos) << entries[3].reason;
  EXPECT_NE(entries[3].reason.find("logs/launched_height0.05.log"), std::string::npos) << entries[3].reason;
  EXPECT_NE(run.output.find("failed     launched_height0.05: "), std::string::npos) << run.output;
  // Left as it is unless asked: a second call runs nothing.
  const Result again = talus("sweep run '" + sweep.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(again.code, 1) << again.output;
  EXPECT_NE(again.output.find("--retry-failed"), std::string::npos) << again.output;
}

TEST(Sweep, BadSweepFilesAreRefusedBeforeAnythingRuns) {
  const std::string good = column_sweep("0.02");
  struct Case {
    std::string name, text, message;
  };
  std::string misspelt = good;
  misspelt.replace(misspelt.find("values ="), 8, "valeus =");
  std::string wrong_key = good;
  wrong_key.replace(wrong_key.find("generators.column.height"), 24, "generators.column.hieght");
  std::string wrong_value = good;
  wrong_value.replace(wrong_value.find("0.075"), 5, "\"tall\"");
  const Case cases[] = {
      {"misspelt", misspelt, "line 9: unknown key 'valeus' in series 'square' [[series.axis]] 1 (did you mean 'values'?)"},
      {"wrong_key", wrong_key, "line 2 (series square): run square_H0.025 is not a valid scene"},
      {"wrong_value", wrong_value, "run square_Htall is not a valid scene"},
      {"no_series", "description = \"nothing\"\n", "a sweep needs at least one [[series]]"},
      {"missing_scene", "[[series]]\nname = \"a\"\nscene = \"nowhere.toml\"\n", "line 3: series 'a' names the scene 'nowhere.toml', which is no file"},
  };
  for (const Case& c : cases) {
    const fs::path sweep = write_file(c.name + ".toml", c.text);
    const fs::path out = work_dir() / ("bad_" + c.name);
    const Result run = talus("sweep run '" + sweep.string() + "' --out '" + out.string() + "'");
    EXPECT_EQ(run.code, 2) << c.name << ": " << run.output;
    EXPECT_NE(run.output.find(sweep.string()), std::string::npos) << c.name << ": " << run.output;
    EXPECT_NE(run.output.find(c.message), std::string::npos) << c.name << ": " << run.output;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
  // The wrong key's scene message names the key and its nearest valid one.
  const Result key = talus("sweep run '" + (work_dir() / "wrong_key.toml").string() + "' --out '" +
                           (work_dir() / "bad_key").string() + "'");
  EXPECT_NE(key.output.find("hieght"), std::string::npos) << key.output;
  EXPECT_NE(key.output.find("height"), std::string::npos) << key.output;

  // A directory made from another sweep file is refused, naming the line that differs.
  const fs::path first = write_file("first.toml", good), other = write_file("other.toml", column_sweep("0.03"));
  const fs::path out = work_dir() / "first";
  ASSERT_EQ(talus("sweep run '" + first.string() + "' --out '" + out.string() + "'").code, 0);
  const Result refused = talus("sweep run '" + other.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(refused.output.find("was made from another sweep file"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("simulation.duration=0.03"), std::string::npos) << refused.output;
  // So is a directory that is no sweep's.
  fs::create_directories(work_dir() / "plain");
  std::ofstream(work_dir() / "plain" / "notes.txt") << "mine\n";
  const Result plain = talus("sweep run '" + first.string() + "' --out '" + (work_dir() / "plain").string() + "'");
  EXPECT_EQ(plain.code, 2) << plain.output;
  EXPECT_NE(plain.output.find("is no sweep directory"), std::string::npos) << plain.output;
}

}  // namespace
