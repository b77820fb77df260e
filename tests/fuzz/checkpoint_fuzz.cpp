// libFuzzer target: the checkpoint reader (io/checkpoint.hpp) on any bytes,
// twice: as they are (the magic and checksum checks), and with the last 8
// bytes replaced by the body's true checksum, so that mutations reach the
// block parser behind it. A file it refuses must be refused with a
// CheckpointError; one it accepts must serialise to bytes that read back to
// the same bytes. Any other exception, a crash or a sanitizer report is a
// defect.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "io/checkpoint.hpp"
#include "io/content_hash.hpp"

namespace {

void read(const std::string& bytes) {
  try {
    const std::string written = talus::io::Checkpoint::parse(bytes, "fuzz.bin").bytes();
    if (talus::io::Checkpoint::parse(written, "written.bin").bytes() != written) std::abort();
  } catch (const talus::io::CheckpointError&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  read(bytes);
  if (bytes.size() >= sizeof(std::uint64_t)) {
    const std::size_t body = bytes.size() - sizeof(std::uint64_t);
    const std::uint64_t sum = talus::io::fnv1a64(bytes.data(), body);
    std::memcpy(&bytes[body], &sum, sizeof sum);
    read(bytes);
  }
  return 0;
}
