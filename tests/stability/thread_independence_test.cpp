// Thread independence (tests/stability/README.md): the same scene run by
// talus on 1 and on 2 OpenMP threads ends in the same engine state, bit for
// bit (every engine block of the final checkpoint: grain state, contact
// history, dissipation): the pair and gather orders are fixed and no sum
// depends on the thread count. The default scene (173 Voronoi grains
// collapsing, 0.1 s) and the sphere pyramid (0.2 s). The GPU's agreement with
// the CPU is in distribution, not in bits (bench/agreement/).
#include "test_paths.hpp"
#include "work_files.hpp"

#include "io/checkpoint.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <string>

namespace talus::test {
namespace {

namespace fs = std::filesystem;

int run_talus(const std::string& scene, const std::string& sets, int threads, const fs::path& out) {
  const std::string command = "env OMP_PROC_BIND=false '" + std::string(TALUS_BINARY) + "' run '" +
                              std::string(TALUS_SOURCE_DIR) + "/" + scene + "' " + sets + " --threads " +
                              std::to_string(threads) + " --out '" + out.string() + "' --force > '" + out.string() +
                              ".log' 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void expect_same_run_on_one_and_two_threads(const std::string& name, const std::string& scene,
                                            const std::string& sets) {
  const fs::path one = work_dir() / (name + "_1"), two = work_dir() / (name + "_2");
  ASSERT_EQ(run_talus(scene, sets, 1, one), 0) << read_file(one.string() + ".log");
  ASSERT_EQ(run_talus(scene, sets, 2, two), 0) << read_file(two.string() + ".log");
  const io::Checkpoint a = io::read_checkpoint((one / "checkpoint.bin").string());
  const io::Checkpoint b = io::read_checkpoint((two / "checkpoint.bin").string());
  EXPECT_EQ(a.integer("threads"), 1);
  EXPECT_EQ(b.integer("threads"), 2);
  int blocks = 0;
  for (const std::string& block : a.names()) {
    if (block.rfind("engine.", 0) != 0) continue;
    ++blocks;
    if (a.is_doubles(block))
      EXPECT_EQ(a.doubles(block), b.doubles(block)) << name << ": " << block;
    else
      EXPECT_EQ(a.integers(block), b.integers(block)) << name << ": " << block;
  }
  EXPECT_GT(blocks, 3) << name;
}

TEST(ThreadIndependence, VoronoiColumnOnOneAndTwoThreadsIsBitwiseTheSame) {
  expect_same_run_on_one_and_two_threads("default", "configs/default.toml",
                                         "--set simulation.duration=0.1 --set output.frame_interval=0.05");
}

TEST(ThreadIndependence, SpherePyramidOnOneAndTwoThreadsIsBitwiseTheSame) {
  expect_same_run_on_one_and_two_threads("pyramid", "configs/examples/sphere_pyramid.toml", "");
}

}  // namespace
}  // namespace talus::test
