#pragma once
// Files that are never left half-written: the text goes to PATH.part, which
// then replaces PATH (a rename, atomic on one file system). The checkpoint,
// the XDMF, the resolved scene, the sweep's manifest and state files, the
// analysis results use it.
#include <string>

namespace talus::io {

// Throws std::runtime_error naming the file when it cannot write or rename.
void write_text_atomically(const std::string& path, const std::string& text);

}  // namespace talus::io
