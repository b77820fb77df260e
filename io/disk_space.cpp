#include "io/disk_space.hpp"

#include <sys/statvfs.h>

#include <filesystem>
#include <sstream>

namespace talus::io {

std::string full_disk_note(const std::string& path) {
  std::filesystem::path at = path.empty() ? std::filesystem::path(".") : std::filesystem::path(path);
  std::error_code ec;
  while (!at.empty() && !std::filesystem::exists(at, ec)) at = at.parent_path();
  if (at.empty()) at = ".";
  struct statvfs fs {};
  if (statvfs(at.c_str(), &fs) != 0) return "";
  const double free_bytes = static_cast<double>(fs.f_bavail) * static_cast<double>(fs.f_frsize);
  const double total = static_cast<double>(fs.f_blocks) * static_cast<double>(fs.f_frsize);
  if (total == 0) return "";  // a pseudo file system (/proc, /sys) holds no data: not full
  // Full: less than 1 MiB or 0.1 % left (HDF5 writes in chunks of up to a few MiB).
  if (free_bytes >= 1048576.0 && free_bytes >= 1e-3 * total) return "";
  std::ostringstream out;
  out.precision(4);
  out << "the file system holding " << at.string() << " is full (" << free_bytes / 1024 << " KiB free of "
      << total / 1024 << " KiB)";
  return out.str();
}

}  // namespace talus::io
