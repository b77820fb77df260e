#pragma once
// Checkpoints: a binary file of named arrays (the resolved scene, the step
// counter, the grain state and whatever else the time loop hands over),
// with a checksum, written as PATH.part and renamed, so a checkpoint under
// its final name is always whole.
//
// File layout (little-endian as the host; the header records it):
//   "TALUSCKP" | u32 version | u32 block count | blocks | u64 FNV-1a of all before
//   block: u32 name length | name | u8 type | u64 element count | elements
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus::io {

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Checkpoint {
 public:
  void put(const std::string& name, const std::vector<double>& values);
  void put(const std::string& name, const std::vector<std::int64_t>& values);
  void put(const std::string& name, const std::string& text);
  void put(const std::string& name, double value) { put(name, std::vector<double>{value}); }
  void put(const std::string& name, std::int64_t value) { put(name, std::vector<std::int64_t>{value}); }

  // Throw CheckpointError naming the block when it is missing or of another type.
  std::vector<double> doubles(const std::string& name) const;
  std::vector<std::int64_t> integers(const std::string& name) const;
  std::string text(const std::string& name) const;
  double real(const std::string& name) const;
  std::int64_t integer(const std::string& name) const;
  bool has(const std::string& name) const { return blocks_.count(name) > 0; }
  bool is_doubles(const std::string& name) const { return has(name) && blocks_.at(name).type == Doubles; }
  std::vector<std::string> names() const;

  // Serialised form; parse() checks magic, version and checksum.
  std::string bytes() const;
  static Checkpoint parse(const std::string& bytes, const std::string& origin);

 private:
  enum Type : std::uint8_t { Doubles = 1, Integers = 2, Text = 3 };
  struct Block {
    Type type;
    std::string data;  // raw elements
    std::uint64_t count;
  };
  const Block& block(const std::string& name, Type type) const;
  std::map<std::string, Block> blocks_;
};

void write_checkpoint(const std::string& path, const Checkpoint& checkpoint);
Checkpoint read_checkpoint(const std::string& path);

}  // namespace talus::io
