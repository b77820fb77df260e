#pragma once
// A check of TOML text before toml++ parses it. TOML allows bytes outside
// ASCII only inside strings and comments; toml++ 3.3 (Debian 12) reaches
// undefined behaviour on some of them elsewhere (its Unicode whitespace test
// hits TOML_UNREACHABLE for, e.g., U+03FD where a value starts; found by
// tests/fuzz/run_fuzz.sh), so such text is refused before it is parsed.
#include <string>

namespace talus::io {

struct TextPlace {
  int line = 0;    // 1-based; 0: nowhere
  int column = 0;  // 1-based, in bytes
};

// The first byte outside ASCII that stands outside a string or a comment.
TextPlace non_ascii_outside_strings(const std::string& text);

}  // namespace talus::io
