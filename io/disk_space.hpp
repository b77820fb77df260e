#pragma once
// Whether the file system that holds a path has run out of room: what a
// failed write of run.h5 or a checkpoint is explained by.
#include <string>

namespace talus::io {

// "" when the file system holding `path` (or its nearest existing parent)
// has room; else "the file system holding PATH is full (N KiB free of M)".
std::string full_disk_note(const std::string& path);

}  // namespace talus::io
