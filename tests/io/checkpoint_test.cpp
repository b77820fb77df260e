// Checkpoint files: bit-exact round trip, atomic replacement, and refusal of
// damaged or foreign files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "io/checkpoint.hpp"

namespace {

namespace fs = std::filesystem;
using talus::io::Checkpoint;
using talus::io::CheckpointError;

Checkpoint sample() {
  Checkpoint c;
  c.put("scene", std::string("[simulation]\nduration = 1.0\n"));
  c.put("step", std::int64_t{123456789012});
  c.put("time", 0.1 + 0.2);
  c.put("position", std::vector<double>{1.0 / 3.0, -0.0, std::numeric_limits<double>::denorm_min(), 1e308});
  c.put("ids", std::vector<std::int64_t>{-1, 0, 1});
  return c;
}

TEST(Checkpoint, RoundTripIsBitExact) {
  const fs::path path = fs::temp_directory_path() / ("talus_ckpt_" + std::to_string(::getpid()) + ".bin");
  talus::io::write_checkpoint(path.string(), sample());
  EXPECT_FALSE(fs::exists(path.string() + ".part"));
  const Checkpoint back = talus::io::read_checkpoint(path.string());
  EXPECT_EQ(back.text("scene"), "[simulation]\nduration = 1.0\n");
  EXPECT_EQ(back.integer("step"), 123456789012);
  EXPECT_EQ(back.real("time"), 0.1 + 0.2);
  const auto position = back.doubles("position");
  const auto expected = sample().doubles("position");
  ASSERT_EQ(position.size(), expected.size());
  EXPECT_EQ(std::memcmp(position.data(), expected.data(), expected.size() * sizeof(double)), 0);
  EXPECT_TRUE(std::signbit(position[1]));
  EXPECT_EQ(back.integers("ids"), (std::vector<std::int64_t>{-1, 0, 1}));
  EXPECT_EQ(back.bytes(), sample().bytes());
  fs::remove(path);
}

TEST(Checkpoint, ReplacingKeepsAWholeFile) {
  const fs::path path = fs::temp_directory_path() / ("talus_ckpt_replace_" + std::to_string(::getpid()) + ".bin");
  talus::io::write_checkpoint(path.string(), sample());
  Checkpoint newer = sample();
  newer.put("step", std::int64_t{7});
  talus::io::write_checkpoint(path.string(), newer);
  EXPECT_EQ(talus::io::read_checkpoint(path.string()).integer("step"), 7);
  fs::remove(path);
}

TEST(Checkpoint, DamagedTruncatedAndForeignFilesAreRefused) {
  const std::string bytes = sample().bytes();
  std::string damaged = bytes;
  damaged[damaged.size() / 2] ^= 0x01;
  EXPECT_THROW(Checkpoint::parse(damaged, "damaged"), CheckpointError);
  try {
    Checkpoint::parse(damaged, "damaged");
  } catch (const CheckpointError& e) {
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos);
  }
  EXPECT_THROW(Checkpoint::parse(bytes.substr(0, bytes.size() - 9), "truncated"), CheckpointError);
  EXPECT_THROW(Checkpoint::parse("HDF5 file, not ours at all", "foreign"), CheckpointError);
  EXPECT_THROW(sample().real("missing"), CheckpointError);
  EXPECT_THROW(sample().text("step"), CheckpointError);
  EXPECT_THROW(talus::io::read_checkpoint("/nonexistent/checkpoint.bin"), CheckpointError);
}

}  // namespace
