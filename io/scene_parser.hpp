#pragma once
// Scene files (TOML) in and out. Every error names the file, the line, the
// key and what is accepted; an unknown key is an error with the nearest
// valid key suggested; nothing misspelt falls back to a default. The keys,
// their units, defaults and ranges are the table in io/scene_schema.cpp
// (listed in io/scene_reference.md).
#include <stdexcept>
#include <string>
#include <vector>

#include "io/scene.hpp"

namespace talus::io {

// All the problems found in one scene, one message each.
class SceneError : public std::runtime_error {
 public:
  explicit SceneError(std::vector<std::string> messages);
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::vector<std::string> messages_;
};

// Reads a scene file. `overrides` are "path.key=value" assignments (the
// command line's --set), applied to the file's tables before anything is
// checked, so an override is held to the same rules as the file. A path
// names tables by key, array elements by index (materials[0] or
// materials.0) or by their `name` (materials.grain.friction=0.3); the value
// is TOML ("1e-6", "[0, 0, -9.8]", "\"rest\"") or else a bare string (auto);
// an empty value ("simulation.duration=") removes the key.
Scene parse_scene_file(const std::string& path, const std::vector<std::string>& overrides = {});
Scene parse_scene_text(const std::string& text, const std::string& source_name,
                       const std::vector<std::string>& overrides = {});

// Where two resolved scenes differ, comment lines aside: "" if nowhere, else
// the first differing line ("resolved scene line N: NAME_A has '...', NAME_B
// has '...'").
// `ignored`: keys left out of the comparison, as "table.key" or "table.*".
std::string scene_difference(const std::string& a, const std::string& b, const std::string& name_a,
                             const std::string& name_b, const std::vector<std::string>& ignored = {});

// A scene recorded by a run (run.h5's resolved scene), possibly by an
// earlier talus: keys since retired are dropped, everything else is held to
// the rules of parse_scene_text.
Scene parse_recorded_scene_text(const std::string& text, const std::string& source_name);

// The scene as TOML with every default written out, in the reference's
// order. Parsing it gives back the same Scene.
std::string resolved_scene_toml(const Scene& scene);

// A recorded resolved scene (a checkpoint's) written out again by this
// talus: keys added since it was recorded appear at their defaults, which
// keep the behaviour of the talus that recorded it, so that a resume
// compares only what the steps depend on. Text that no longer parses is
// returned as it is (the comparison then names the difference).
std::string rewritten_recorded_scene(const std::string& text);

// What names a resolved scene (talus bench, sweeps): the hash of its
// resolved TOML without the comment lines, so the same scene read from
// another file or directory has the same hash. 16 hexadecimal digits.
std::string scene_hash(const Scene& scene);

// The key reference (io/scene_reference.md), generated from the key table.
std::string scene_reference_markdown();

}  // namespace talus::io
