// libFuzzer target: the scene parser (io/scene_parser.hpp) on any bytes. A
// scene it refuses must be refused with a SceneError; one it accepts must
// write a resolved scene that parses again to the same resolved text
// (comment lines aside). Any
// other exception, a crash or a sanitizer report is a defect.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "io/scene_parser.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  talus::io::Scene scene;
  try {
    scene = talus::io::parse_scene_text(text, "fuzz.toml");
  } catch (const talus::io::SceneError&) {
    return 0;
  }
  const std::string resolved = talus::io::resolved_scene_toml(scene);
  const std::string again = talus::io::resolved_scene_toml(talus::io::parse_scene_text(resolved, "resolved.toml"));
  // Comment lines name the source file: the rest must read back to itself.
  if (!talus::io::scene_difference(resolved, again, "resolved", "read back").empty()) std::abort();
  return 0;
}
