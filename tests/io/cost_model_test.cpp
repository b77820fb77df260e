// The cost model: measurements written by talus bench --record-cost read back
// as written; a prediction takes the same device, backend and family, the
// grain counts within a factor 4 when there are any, scales host rates by
// the thread count, and spans the slowest to the fastest rate; a malformed
// file is refused naming the file and the entry.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "io/cost_model.hpp"

namespace {

namespace fs = std::filesystem;
using talus::io::CostMeasurement;

fs::path fresh_file(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("talus_cost_model_" + std::to_string(::getpid()) + "_" + name);
  fs::remove(p);
  return p;
}

CostMeasurement measurement(const std::string& device, const std::string& backend, std::int64_t threads,
                            const std::string& family, std::int64_t grains, double rate) {
  CostMeasurement m;
  m.device = device;
  m.backend = backend;
  m.threads = threads;
  m.family = family;
  m.grains = grains;
  m.particle_steps_per_second = rate;
  m.scene = "configs/bench/x \"quoted\".toml";
  m.scene_hash = "0123456789abcdef";
  m.commit = "abc";
  m.date = "2026-12-16T00:00:00Z";
  return m;
}

TEST(CostModel, MeasurementsReadBackAsWritten) {
  const fs::path file = fresh_file("roundtrip.toml");
  EXPECT_TRUE(talus::io::read_cost_model(file.string()).empty());  // no file: no measurement
  CostMeasurement a = measurement("NVIDIA H100 80GB HBM3", "Cuda", 135168, "polyhedra", 24999, 2.9e7);
  a.mid_flow = true;
  talus::io::append_cost_measurement(file.string(), a);
  talus::io::append_cost_measurement(file.string(), measurement("AMD EPYC", "OpenMP", 2, "spheres", 100000, 5.6e6));
  const auto read = talus::io::read_cost_model(file.string());
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].device, a.device);
  EXPECT_EQ(read[0].backend, "Cuda");
  EXPECT_EQ(read[0].threads, 135168);
  EXPECT_EQ(read[0].family, "polyhedra");
  EXPECT_EQ(read[0].grains, 24999);
  EXPECT_DOUBLE_EQ(read[0].particle_steps_per_second, 2.9e7);
  EXPECT_TRUE(read[0].mid_flow);
  EXPECT_EQ(read[0].scene, a.scene);
  EXPECT_EQ(read[1].family, "spheres");
  EXPECT_FALSE(read[1].mid_flow);
  fs::remove(file);
}

TEST(CostModel, PredictionUsesTheSameDeviceBackendAndFamilyNearTheGrainCount) {
  const std::vector<CostMeasurement> model = {
      measurement("GPU A", "Cuda", 1000, "polyhedra", 5000, 1.5e7),
      measurement("GPU A", "Cuda", 1000, "polyhedra", 25000, 3.0e7),
      measurement("GPU A", "Cuda", 1000, "polyhedra", 1000000, 9.0e7),  // more than 4x away from 20000
      measurement("GPU A", "Cuda", 1000, "spheres", 20000, 8.0e8),       // another family
      measurement("GPU B", "Cuda", 1000, "polyhedra", 20000, 1.0e6),     // another device
      measurement("GPU A", "Cuda", 2000, "polyhedra", 20000, 1.0e6),     // another card's concurrency
  };
  const auto p = talus::io::predict_cost(model, "GPU A", "Cuda", 1000, "polyhedra", 20000, 1000);
  ASSERT_TRUE(p.known);
  EXPECT_EQ(p.measurements, 2);
  EXPECT_FALSE(p.extrapolated);
  EXPECT_DOUBLE_EQ(p.rate_low, 1.5e7);
  EXPECT_DOUBLE_EQ(p.rate_high, 3.0e7);
  EXPECT_EQ(p.grains_low, 5000);
  EXPECT_EQ(p.grains_high, 25000);
  EXPECT_DOUBLE_EQ(p.low_seconds, 1000.0 * 20000 / 3.0e7);
  EXPECT_DOUBLE_EQ(p.high_seconds, 1000.0 * 20000 / 1.5e7);
  const std::string line = talus::io::format_cost(p, 1000, true, "GPU A", "Cuda", "polyhedra", "f.toml");
  EXPECT_NE(line.find("for at most 1000 steps, from 2 talus bench measurements of polyhedra at 5000 to 25000 grains"),
            std::string::npos)
      << line;

  // Far from every measured count: all of them, said to be extrapolated.
  const auto far = talus::io::predict_cost(model, "GPU A", "Cuda", 1000, "polyhedra", 100, 10);
  ASSERT_TRUE(far.known);
  EXPECT_TRUE(far.extrapolated);
  EXPECT_EQ(far.measurements, 3);
  EXPECT_DOUBLE_EQ(far.rate_high, 9.0e7);

  const auto none = talus::io::predict_cost(model, "GPU C", "Cuda", 1000, "polyhedra", 20000, 10);
  EXPECT_FALSE(none.known);
  EXPECT_NE(talus::io::format_cost(none, 10, false, "GPU C", "Cuda", "polyhedra", "f.toml").find("--record-cost"),
            std::string::npos);
}

TEST(CostModel, HostRatesScaleWithTheThreadCount) {
  const std::vector<CostMeasurement> model = {measurement("CPU", "OpenMP", 2, "polyhedra", 1600, 1.0e5)};
  const auto one = talus::io::predict_cost(model, "CPU", "OpenMP", 1, "polyhedra", 1600, 100);
  ASSERT_TRUE(one.known);
  EXPECT_TRUE(one.thread_scaled);
  EXPECT_DOUBLE_EQ(one.rate_low, 5.0e4);
  const auto two = talus::io::predict_cost(model, "CPU", "OpenMP", 2, "polyhedra", 1600, 100);
  EXPECT_FALSE(two.thread_scaled);
  EXPECT_DOUBLE_EQ(two.rate_low, 1.0e5);
}

TEST(CostModel, MalformedFilesNameTheFileAndTheEntry) {
  const fs::path syntax = fresh_file("syntax.toml");
  std::ofstream(syntax) << "[[measurement]]\ndevice = \"x\n";
  try {
    talus::io::read_cost_model(syntax.string());
    ADD_FAILURE() << "a broken file was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(syntax.string() + ":"), std::string::npos) << e.what();
  }
  const fs::path missing = fresh_file("missing.toml");
  std::ofstream(missing) << "[[measurement]]\ndevice = \"x\"\nbackend = \"Cuda\"\nfamily = \"spheres\"\n"
                            "threads = 1\ngrains = 10\n";
  try {
    talus::io::read_cost_model(missing.string());
    ADD_FAILURE() << "an entry without its rate was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string() + ": measurement[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("particle_steps_per_second"), std::string::npos) << e.what();
  }
  fs::remove(syntax);
  fs::remove(missing);
}

}  // namespace
