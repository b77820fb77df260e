// The resolved scene: every key of the table written out, defaults included
// (an empty list that is its key's default left out).
#include <sstream>

#include "io/content_hash.hpp"
#include "io/scene_parser.hpp"
#include "io/scene_schema.hpp"

namespace talus::io {

namespace {

void write_keys(std::ostringstream& out, const std::vector<schema::KeySpec>& keys, const Scene& scene,
                std::size_t index) {
  for (const auto& spec : keys) {
    if (!spec.condition_key.empty()) {
      // A conditional key is written only where it applies (the parser refuses it elsewhere).
      const schema::KeySpec* condition = nullptr;
      for (const auto& other : keys)
        if (other.key == spec.condition_key) condition = &other;
      const auto current = condition->get(scene, index);
      bool applies = false;
      for (const auto& v : spec.condition_values) applies = applies || (current && current->text == v);
      if (!applies) continue;
    }
    const auto value = spec.get(scene, index);
    if (!value) continue;  // an Optional key the scene does not use
    // An empty list whose default is empty (domain.periodic of a closed box)
    // reads back the same when left out, and a scene from before the key
    // resolves as it did (its checkpoints resume).
    if (spec.kind == schema::ValueKind::StringList && value->texts.empty() && spec.default_value &&
        spec.default_value->texts.empty())
      continue;
    out << spec.key << " = " << schema::to_toml(spec, *value) << "\n";
  }
}

}  // namespace

std::string resolved_scene_toml(const Scene& scene) {
  std::ostringstream out;
  out << "# Resolved scene: every default written out. Source: " << scene.source << "\n";
  write_keys(out, schema::root_keys(), scene, 0);
  for (const auto& table : schema::scene_tables()) {
    if (!table.is_array) {
      std::ostringstream keys;
      write_keys(keys, table.keys, scene, 0);
      if (!keys.str().empty()) out << "\n[" << table.name << "]\n" << keys.str();
      continue;
    }
    for (std::size_t i = 0; i < table.count(scene); ++i) {
      out << "\n[[" << table.name << "]]\n";
      write_keys(out, table.keys, scene, i);
    }
  }
  return out.str();
}

std::string scene_hash(const Scene& scene) {
  std::istringstream in(resolved_scene_toml(scene));
  std::string line, content;
  while (std::getline(in, line))
    if (line.rfind('#', 0) != 0) content += line + "\n";
  return fnv1a64_hex(content);
}

}  // namespace talus::io
