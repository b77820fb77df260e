#pragma once
// FNV-1a (64 bit) of bytes: the checksum of checkpoints and the hash that
// names a resolved scene. Not cryptographic: it tells apart files and
// scenes, it does not guard them against tampering.
#include <cstdint>
#include <string>

namespace talus::io {

std::uint64_t fnv1a64(const char* data, std::size_t size);
// As 16 lower-case hexadecimal digits.
std::string fnv1a64_hex(const std::string& bytes);

}  // namespace talus::io
