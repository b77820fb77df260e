#include "io/checkpoint.hpp"

#include <cstring>
#include <fstream>
#include <sstream>

#include "io/content_hash.hpp"
#include "io/atomic_file.hpp"

namespace talus::io {

namespace {

constexpr char kMagic[8] = {'T', 'A', 'L', 'U', 'S', 'C', 'K', 'P'};
// 2: the engine's carried state (contact history, body-frame spins, last
// forces, dissipation totals) under "engine.*"; 1 held the grain state only.
constexpr std::uint32_t kVersion = 2;

template <class T>
void append_raw(std::string& out, const T& value) {
  out.append(reinterpret_cast<const char*>(&value), sizeof(T));
}

class Cursor {
 public:
  Cursor(const std::string& bytes, std::string origin) : bytes_(bytes), origin_(std::move(origin)) {}
  template <class T>
  T read() {
    T value;
    std::memcpy(&value, take(sizeof(T)), sizeof(T));
    return value;
  }
  const char* take(std::size_t size) {
    if (size > bytes_.size() - position_) throw CheckpointError(origin_ + ": checkpoint is truncated");
    const char* p = bytes_.data() + position_;
    position_ += size;
    return p;
  }
  std::size_t position() const { return position_; }

 private:
  const std::string& bytes_;
  std::string origin_;
  std::size_t position_ = 0;
};

}  // namespace

void Checkpoint::put(const std::string& name, const std::vector<double>& values) {
  blocks_[name] = {Doubles, std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(double)),
                   values.size()};
}
void Checkpoint::put(const std::string& name, const std::vector<std::int64_t>& values) {
  blocks_[name] = {Integers,
                   std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(std::int64_t)),
                   values.size()};
}
void Checkpoint::put(const std::string& name, const std::string& text) { blocks_[name] = {Text, text, text.size()}; }

const Checkpoint::Block& Checkpoint::block(const std::string& name, Type type) const {
  const auto it = blocks_.find(name);
  if (it == blocks_.end()) throw CheckpointError("checkpoint has no block '" + name + "'");
  if (it->second.type != type) throw CheckpointError("checkpoint block '" + name + "' has another type");
  return it->second;
}

std::vector<double> Checkpoint::doubles(const std::string& name) const {
  const Block& b = block(name, Doubles);
  std::vector<double> values(b.count);
  if (b.count) std::memcpy(values.data(), b.data.data(), b.data.size());
  return values;
}
std::vector<std::int64_t> Checkpoint::integers(const std::string& name) const {
  const Block& b = block(name, Integers);
  std::vector<std::int64_t> values(b.count);
  if (b.count) std::memcpy(values.data(), b.data.data(), b.data.size());
  return values;
}
std::vector<std::string> Checkpoint::names() const {
  std::vector<std::string> out;
  for (const auto& entry : blocks_) out.push_back(entry.first);
  return out;
}
std::string Checkpoint::text(const std::string& name) const { return block(name, Text).data; }
double Checkpoint::real(const std::string& name) const {
  const auto v = doubles(name);
  if (v.size() != 1) throw CheckpointError("checkpoint block '" + name + "' is not one number");
  return v[0];
}
std::int64_t Checkpoint::integer(const std::string& name) const {
  const auto v = integers(name);
  if (v.size() != 1) throw CheckpointError("checkpoint block '" + name + "' is not one integer");
  return v[0];
}

std::string Checkpoint::bytes() const {
  std::string out(kMagic, sizeof kMagic);
  append_raw(out, kVersion);
  append_raw(out, static_cast<std::uint32_t>(blocks_.size()));
  for (const auto& [name, b] : blocks_) {
    append_raw(out, static_cast<std::uint32_t>(name.size()));
    out += name;
    append_raw(out, static_cast<std::uint8_t>(b.type));
    append_raw(out, static_cast<std::uint64_t>(b.count));
    out += b.data;
  }
  append_raw(out, fnv1a64(out.data(), out.size()));
  return out;
}

Checkpoint Checkpoint::parse(const std::string& bytes, const std::string& origin) {
  if (bytes.size() < sizeof kMagic + 16 || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0)
    throw CheckpointError(origin + ": not a talus checkpoint");
  std::uint64_t stored;
  std::memcpy(&stored, bytes.data() + bytes.size() - sizeof stored, sizeof stored);
  if (stored != fnv1a64(bytes.data(), bytes.size() - sizeof stored))
    throw CheckpointError(origin + ": checkpoint is damaged (checksum mismatch)");
  const std::string body = bytes.substr(0, bytes.size() - sizeof stored);
  Cursor cursor(body, origin);
  cursor.take(sizeof kMagic);
  const auto version = cursor.read<std::uint32_t>();
  if (version != kVersion)
    throw CheckpointError(origin + ": checkpoint version " + std::to_string(version) + ", this talus reads " +
                          std::to_string(kVersion) +
                          (version < kVersion ? " (an older checkpoint holds no contact history: run the scene again)"
                                              : " (written by a newer talus)"));
  const auto count = cursor.read<std::uint32_t>();
  Checkpoint checkpoint;
  for (std::uint32_t k = 0; k < count; ++k) {
    const auto name_size = cursor.read<std::uint32_t>();
    const std::string name(cursor.take(name_size), name_size);
    const auto type = static_cast<Type>(cursor.read<std::uint8_t>());
    const auto elements = cursor.read<std::uint64_t>();
    std::size_t element_size = 0;
    switch (type) {
      case Doubles: element_size = sizeof(double); break;
      case Integers: element_size = sizeof(std::int64_t); break;
      case Text: element_size = 1; break;
      default: throw CheckpointError(origin + ": block '" + name + "' has an unknown type");
    }
    const char* data = cursor.take(elements * element_size);
    checkpoint.blocks_[name] = {type, std::string(data, elements * element_size), elements};
  }
  return checkpoint;
}

void write_checkpoint(const std::string& path, const Checkpoint& checkpoint) {
  write_text_atomically(path, checkpoint.bytes());
}

Checkpoint read_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path + ": cannot open the checkpoint");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return Checkpoint::parse(bytes.str(), path);
}

}  // namespace talus::io
