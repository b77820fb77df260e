#include "io/json.hpp"

#include <cstdio>

namespace talus::io {

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
      out += buffer;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string json_error(const std::string& what, const std::vector<std::string>& messages) {
  std::string out = "{\n  \"error\": " + json_string(what) + ",\n  \"messages\": [";
  for (std::size_t k = 0; k < messages.size(); ++k) out += (k ? ", " : "") + json_string(messages[k]);
  return out + "]\n}\n";
}

}  // namespace talus::io
