// Reads scene TOML against the key table (io/scene_schema.cpp).
#include "io/scene_parser.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "io/scene_schema.hpp"
#include "io/toml_text.hpp"

namespace talus::io {

namespace {

std::string join_messages(const std::vector<std::string>& messages) {
  std::string out;
  for (const auto& m : messages) out += (out.empty() ? "" : "\n") + m;
  return out;
}

}  // namespace

SceneError::SceneError(std::vector<std::string> messages)
    : std::runtime_error(join_messages(messages)), messages_(std::move(messages)) {}

namespace {

using schema::Diagnostics;
using schema::KeySpec;
using schema::Place;
using schema::Presence;
using schema::TableSpec;
using schema::Value;
using schema::ValueKind;

Place place_of(const toml::source_region& source, const std::string& fallback) {
  Place place;
  place.file = source.path ? *source.path : fallback;
  place.line = source.begin.line;
  return place;
}

std::string type_name(const toml::node& node) {
  std::ostringstream out;
  out << node.type();
  return out.str();
}

std::string list_of(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i ? ", " : "") + names[i];
  return out;
}

// The name an element of an array table answers to in --set paths when the
// file gives none (the same rule the table's resolve applies).
std::string default_element_name(const std::string& table, std::size_t index, const toml::table& element) {
  if (table == "walls") return "wall" + std::to_string(index);
  if (table == "generators") {
    const std::string type = element["type"].value_or(std::string("column"));
    return index == 0 ? type : type + std::to_string(index);
  }
  return "";
}

// Keys an earlier talus accepted and this one does not: a scene that sets one
// is told why and what to do; a scene recorded by an earlier talus (a run
// file's) is read without them.
struct RetiredKey {
  const char* table;
  const char* key;
  const char* why;
};
constexpr RetiredKey kRetiredKeys[] = {
    {"simulation", "precision", "talus computes in double precision only"},
};

const RetiredKey* retired_key(const std::string& table, const std::string& key) {
  for (const RetiredKey& r : kRetiredKeys)
    if (table == r.table && key == r.key) return &r;
  return nullptr;
}

// The key whose own condition keeps `spec` from applying to the element,
// outermost first (generators.side on a sphere bed: cross_section, which
// applies to columns only), or nullptr where `spec` applies. Every condition
// has been read when this is asked (read_element's order).
const KeySpec* unmet_condition(const TableSpec& table, const KeySpec& spec, const Scene& scene, std::size_t index) {
  if (spec.condition_key.empty()) return nullptr;
  const KeySpec& condition = *table.find(spec.condition_key);
  if (const KeySpec* outer = unmet_condition(table, condition, scene, index)) return outer;
  const auto current = condition.get(scene, index);
  const std::string text = current ? current->text : "";
  const auto& values = spec.condition_values;
  return std::find(values.begin(), values.end(), text) == values.end() ? &spec : nullptr;
}

// Whether a key of `keys` is among the conditions `spec` depends on.
bool depends_on(const TableSpec& table, const KeySpec& spec, const std::set<std::string>& keys) {
  for (const KeySpec* s = &spec; !s->condition_key.empty(); s = table.find(s->condition_key))
    if (keys.count(s->condition_key)) return true;
  return false;
}

class SceneReader {
 public:
  SceneReader(std::string source, Diagnostics& diagnostics) : source_(std::move(source)), diagnostics_(diagnostics) {}

  void apply_override(toml::table& root, const std::string& assignment);
  Scene read(const toml::table& root);

 private:
  bool read_number(const toml::node& node, double& out) const {
    if (node.is_integer()) {
      out = static_cast<double>(node.as_integer()->get());
      return true;
    }
    if (node.is_floating_point()) {
      out = node.as_floating_point()->get();
      return true;
    }
    return false;
  }
  std::optional<Value> read_value(const KeySpec& spec, const toml::node& node, const std::string& path);
  void read_element(const TableSpec& table, const toml::table* node, std::size_t index, Scene& scene);
  // False where the file gives the key a value that is refused.
  bool read_key(const KeySpec& spec, const toml::table* node, Scene& scene, std::size_t index, const std::string& path,
                const Place& table_place);

  std::string source_;
  Diagnostics& diagnostics_;
  std::map<std::string, Place> element_places_;
};

std::optional<Value> SceneReader::read_value(const KeySpec& spec, const toml::node& node, const std::string& path) {
  const Place place = place_of(node.source(), source_);
  const std::string unit = spec.unit.empty() || spec.unit == "-" ? "" : " " + spec.unit;
  auto wrong_type = [&] {
    diagnostics_.error(place, path, "expected " + describe_kind(spec) + ", got " + type_name(node));
    return std::nullopt;
  };
  auto check_range = [&](double v, const std::string& what) {
    if (!std::isfinite(v)) {
      diagnostics_.error(place, path, what + "must be a finite number");
      return false;
    }
    if (spec.range.active() && !spec.range.contains(v)) {
      const std::string text = spec.kind == ValueKind::Integer ? schema::format_number(v) : schema::format_real(v);
      diagnostics_.error(place, path, what + text + unit + " is out of range: accepted " + spec.range.text() + unit);
      return false;
    }
    return true;
  };
  auto read_numbers = [&](const toml::node& n, std::size_t count, std::vector<double>& out, const std::string& what) {
    const toml::array* array = n.as_array();
    if (!array || array->size() != count) return false;
    out.clear();
    for (std::size_t i = 0; i < count; ++i) {
      double v = 0.0;
      if (!read_number(*array->get(i), v)) return false;
      out.push_back(v);
    }
    for (std::size_t i = 0; i < count; ++i)
      if (!check_range(out[i], what + "component " + std::to_string(i) + " = ")) return false;
    return true;
  };

  Value value;
  switch (spec.kind) {
    case ValueKind::Real:
      if (!read_number(node, value.real)) return wrong_type();
      if (!check_range(value.real, "")) return std::nullopt;
      return value;
    case ValueKind::RealOrAuto:
      if (node.is_string()) {
        if (node.as_string()->get() != "auto") return wrong_type();
        value.is_auto = true;
        return value;
      }
      if (!read_number(node, value.real)) return wrong_type();
      if (!check_range(value.real, "")) return std::nullopt;
      return value;
    case ValueKind::Integer:
      if (!node.is_integer()) return wrong_type();
      value.integer = node.as_integer()->get();
      if (!check_range(static_cast<double>(value.integer), "")) return std::nullopt;
      return value;
    case ValueKind::Boolean:
      if (!node.is_boolean()) return wrong_type();
      value.text = node.as_boolean()->get() ? "true" : "false";
      return value;
    case ValueKind::String:
      if (!node.is_string()) return wrong_type();
      value.text = node.as_string()->get();
      if (!spec.choices.empty() &&
          std::find(spec.choices.begin(), spec.choices.end(), value.text) == spec.choices.end()) {
        diagnostics_.error(place, path,
                           "\"" + value.text + "\" is not accepted (did you mean \"" +
                               schema::nearest(value.text, spec.choices) + "\"?): expected " + describe_kind(spec));
        return std::nullopt;
      }
      return value;
    case ValueKind::Vector2:
    case ValueKind::Vector3:
    case ValueKind::Quaternion: {
      const std::size_t count = spec.kind == ValueKind::Vector2 ? 2 : spec.kind == ValueKind::Vector3 ? 3 : 4;
      const std::size_t errors_before = diagnostics_.messages().size();
      if (!read_numbers(node, count, value.numbers, "")) {
        if (diagnostics_.messages().size() == errors_before) return wrong_type();
        return std::nullopt;
      }
      return value;
    }
    case ValueKind::StringList: {
      const toml::array* array = node.as_array();
      if (!array) return wrong_type();
      for (std::size_t i = 0; i < array->size(); ++i) {
        const toml::node& item = *array->get(i);
        if (!item.is_string()) return wrong_type();
        const std::string text = item.as_string()->get();
        if (std::find(spec.choices.begin(), spec.choices.end(), text) == spec.choices.end()) {
          diagnostics_.error(place, path,
                             "\"" + text + "\" is not accepted (did you mean \"" + schema::nearest(text, spec.choices) +
                                 "\"?): expected " + describe_kind(spec));
          return std::nullopt;
        }
        value.texts.push_back(text);
      }
      if (value.texts.size() < spec.min_count) {
        diagnostics_.error(place, path, "needs at least " + std::to_string(spec.min_count) + " entries");
        return std::nullopt;
      }
      return value;
    }
    case ValueKind::Vector2List:
    case ValueKind::Vector3List: {
      const std::size_t count = spec.kind == ValueKind::Vector2List ? 2 : 3;
      const toml::array* array = node.as_array();
      if (!array) return wrong_type();
      for (std::size_t i = 0; i < array->size(); ++i) {
        std::vector<double> point;
        const std::size_t errors_before = diagnostics_.messages().size();
        if (!read_numbers(*array->get(i), count, point, "point " + std::to_string(i) + ", ")) {
          if (diagnostics_.messages().size() == errors_before)
            diagnostics_.error(place, path,
                               "point " + std::to_string(i) + " is not an array of " + std::to_string(count) +
                                   " numbers: expected " + describe_kind(spec));
          return std::nullopt;
        }
        value.points.push_back(point);
      }
      if (value.points.size() < spec.min_count) {
        diagnostics_.error(place, path,
                           "needs at least " + std::to_string(spec.min_count) + " points, got " +
                               std::to_string(value.points.size()));
        return std::nullopt;
      }
      return value;
    }
  }
  return std::nullopt;
}

bool SceneReader::read_key(const KeySpec& spec, const toml::table* node, Scene& scene, std::size_t index,
                           const std::string& path, const Place& table_place) {
  const std::string key_path = path.empty() ? spec.key : path + "." + spec.key;
  const toml::node* value_node = node ? node->get(spec.key) : nullptr;
  if (value_node) {
    scene.key_places[key_path] = place_of(value_node->source(), source_).text();
    const auto value = read_value(spec, *value_node, key_path);
    if (value) spec.set(scene, index, *value);
    return value.has_value();
  }
  switch (spec.presence) {
    case Presence::Default: spec.set(scene, index, *spec.default_value); break;
    case Presence::Required: {
      std::string message = "missing required key '" + spec.key + "' (" + describe_kind(spec) +
                            (spec.unit.empty() || spec.unit == "-" ? "" : ", in " + spec.unit) + ")";
      if (!spec.condition_key.empty()) {
        const auto& values = spec.condition_values;
        message += ", needed where " + spec.condition_key + " is " + list_of(values);
      }
      diagnostics_.error(table_place, key_path, message);
      break;
    }
    case Presence::Derived:
    case Presence::Optional: break;
  }
  return true;
}

void SceneReader::read_element(const TableSpec& table, const toml::table* node, std::size_t index, Scene& scene) {
  const std::string path = table.is_array ? table.name + "[" + std::to_string(index) + "]" : table.name;
  const Place table_place = node ? place_of(node->source(), source_) : Place{source_, 0};
  element_places_[path] = table_place;

  std::set<std::string> given;
  if (node) {
    for (auto&& [key, value] : *node) {
      const std::string name(key.str());
      if (!table.find(name)) {
        // A key added by --set has no source of its own; its value has.
        const auto& source = key.source().path ? key.source() : value.source();
        if (const RetiredKey* retired = retired_key(table.name, name))
          diagnostics_.error(place_of(source, source_), path + "." + name,
                             std::string("this key was removed (") + retired->why + "): delete it");
        else
          diagnostics_.error(place_of(source, source_), path + "." + name,
                             "unknown key (did you mean '" + schema::nearest(name, table.key_names()) +
                                 "'?). Accepted keys: " + list_of(table.key_names()));
        continue;
      }
      given.insert(name);
    }
  }
  const std::size_t errors_before = diagnostics_.messages().size();
  // Keys that apply everywhere first: conditional keys depend on them.
  std::set<std::string> refused;
  for (const KeySpec& spec : table.keys)
    if (spec.condition_key.empty() && !read_key(spec, node, scene, index, path, table_place)) refused.insert(spec.key);
  // Then in table order, which reads every condition before the keys that depend on it.
  for (const KeySpec& spec : table.keys) {
    if (spec.condition_key.empty()) continue;
    // A key that depends on a refused value is not judged: its error would echo that one.
    if (depends_on(table, spec, refused)) {
      refused.insert(spec.key);
      continue;
    }
    const KeySpec* unmet = unmet_condition(table, spec, scene, index);
    if (!unmet) {
      if (!read_key(spec, node, scene, index, path, table_place)) refused.insert(spec.key);
      continue;
    }
    if (!given.count(spec.key)) continue;
    const auto current = table.find(unmet->condition_key)->get(scene, index);
    const std::string current_text = current ? current->text : "";
    std::vector<std::string> instead;
    for (const KeySpec& other : table.keys)
      if (other.condition_key == unmet->condition_key &&
          std::find(other.condition_values.begin(), other.condition_values.end(), current_text) !=
              other.condition_values.end())
        instead.push_back(other.key);
    diagnostics_.error(place_of(node->get(spec.key)->source(), source_), path + "." + spec.key,
                       "applies only where " + unmet->condition_key + " is " + list_of(unmet->condition_values) +
                           ", and here it is \"" + current_text + "\"" +
                           (instead.empty() ? std::string(": remove it")
                                            : ": for \"" + current_text + "\" give " + list_of(instead)));
  }
  // Checks across keys only on keys that were read: no error echoes another.
  if (table.resolve && diagnostics_.messages().size() == errors_before) {
    schema::TableContext context{scene, index, path, table_place, given, diagnostics_};
    table.resolve(context);
  }
}

Scene SceneReader::read(const toml::table& root) {
  Scene scene;
  scene.source = source_;
  std::vector<std::string> top_names;
  for (const auto& table : schema::scene_tables()) top_names.push_back(table.name);
  for (const auto& key : schema::root_keys()) top_names.push_back(key.key);

  for (auto&& [key, value] : root) {
    const std::string name(key.str());
    if (std::find(top_names.begin(), top_names.end(), name) == top_names.end())
      diagnostics_.error(place_of(key.source(), source_), name,
                         "unknown key (did you mean '" + schema::nearest(name, top_names) +
                             "'?). Accepted at the top level: " + list_of(top_names));
  }
  for (const auto& spec : schema::root_keys()) read_key(spec, &root, scene, 0, "", Place{source_, 0});

  for (const auto& table : schema::scene_tables()) {
    const toml::node* node = root.get(table.name);
    const Place place = node ? place_of(node->source(), source_) : Place{source_, 0};
    if (!table.is_array) {
      if (node && !node->is_table()) {
        diagnostics_.error(place, table.name, "must be a table: write [" + table.name + "]");
        continue;
      }
      read_element(table, node ? node->as_table() : nullptr, 0, scene);
      continue;
    }
    if (!node) continue;
    if (!node->is_array_of_tables()) {
      diagnostics_.error(place, table.name,
                         "must be an array of tables: write [[" + table.name + "]] before each entry");
      continue;
    }
    const toml::array& array = *node->as_array();
    for (std::size_t i = 0; i < array.size(); ++i) {
      table.append(scene);
      read_element(table, array.get(i)->as_table(), i, scene);
    }
  }
  if (diagnostics_.empty()) schema::check_scene(scene, element_places_, diagnostics_);
  return scene;
}

// Moves any parsed TOML node into a table (toml++ inserts concrete node types).
void assign(toml::table& table, const std::string& key, toml::node&& node) {
  std::move(node).visit([&](auto&& concrete) { table.insert_or_assign(key, std::move(concrete)); });
}

void SceneReader::apply_override(toml::table& root, const std::string& assignment) {
  const Place place{"--set " + assignment, 0};
  const std::size_t equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0) {
    diagnostics_.error(place, "", "an override is written path.key=value, for example simulation.dt=1e-6");
    return;
  }
  const std::string path = assignment.substr(0, equals);
  const std::string text = assignment.substr(equals + 1);

  // No value: the key is removed, so the scene's default applies again
  // (needed to switch kinds, e.g. simulation.end=rest with duration=).
  const bool remove = text.empty();
  // The value: TOML if it parses as one, else a bare string ("auto", "rest").
  // (Text outside ASCII is no TOML value unless quoted: it is not handed to toml++ bare, io/toml_text.hpp.)
  toml::table holder;
  bool parsed = false;
  if (non_ascii_outside_strings(text).line == 0) {
    try {
      holder = toml::parse("value = " + text, "--set " + assignment);
      parsed = true;
    } catch (const toml::parse_error&) {
    }
  }
  if (!parsed) {
    std::string quoted = "\"";
    for (const char c : text) quoted += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    try {
      holder = toml::parse("value = " + quoted + "\"", "--set " + assignment);
    } catch (const toml::parse_error& error) {
      diagnostics_.error(place, path, "the value is neither TOML nor a plain word: " + std::string(error.description()));
      return;
    }
  }

  // Split "materials[0].friction" and "materials.0.friction" alike.
  std::vector<std::string> segments;
  std::string current;
  for (const char c : path) {
    if (c == '.' || c == '[' || c == ']') {
      if (!current.empty()) segments.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) segments.push_back(current);
  if (segments.empty()) {
    diagnostics_.error(place, "", "empty path: write path.key=value");
    return;
  }

  toml::table* table = &root;
  std::string walked;
  for (std::size_t s = 0; s + 1 < segments.size(); ++s) {
    const std::string& segment = segments[s];
    walked += (walked.empty() ? "" : ".") + segment;
    toml::node* node = table->get(segment);
    const TableSpec* spec = nullptr;
    for (const auto& t : schema::scene_tables())
      if (t.name == segment) spec = &t;
    if (!node) {
      if (spec && !spec->is_array) {
        table->insert(segment, toml::table{});
        node = table->get(segment);
      } else {
        std::vector<std::string> names;
        for (auto&& [key, value] : *table) names.emplace_back(key.str());
        diagnostics_.error(place, walked,
                           "the scene has no table '" + segment + "'" +
                               (names.empty() ? std::string() : " (did you mean '" + schema::nearest(segment, names) + "'?)"));
        return;
      }
    }
    if (node->is_table()) {
      table = node->as_table();
      continue;
    }
    if (node->is_array_of_tables()) {
      toml::array& array = *node->as_array();
      const std::string& selector = segments[++s];
      walked += "." + selector;
      toml::table* chosen = nullptr;
      const bool numeric = !selector.empty() && std::all_of(selector.begin(), selector.end(), ::isdigit);
      std::vector<std::string> names;
      for (std::size_t i = 0; i < array.size(); ++i) {
        toml::table* element = array.get(i)->as_table();
        const toml::node* name_node = element->get("name");
        const std::string name = name_node && name_node->is_string() ? std::string(name_node->as_string()->get())
                                                                      : default_element_name(segment, i, *element);
        names.push_back(name);
        if ((numeric && std::stoul(selector) == i) || (!numeric && name == selector)) chosen = element;
      }
      if (!chosen) {
        diagnostics_.error(place, walked,
                           "no element '" + selector + "' in " + segment + ": give an index 0.." +
                               std::to_string(array.size() - 1) + " or a name (" + list_of(names) + ")");
        return;
      }
      if (s + 1 >= segments.size()) {
        diagnostics_.error(place, walked, "name a key of the element, for example " + walked + ".KEY=VALUE");
        return;
      }
      table = chosen;
      continue;
    }
    diagnostics_.error(place, walked, "is a value, not a table");
    return;
  }
  if (remove) {
    table->erase(segments.back());
    return;
  }
  assign(*table, segments.back(), std::move(*holder.get("value")));
}

Scene parse_with_overrides(toml::table root, const std::string& source_name, const std::vector<std::string>& overrides) {
  Diagnostics diagnostics;
  SceneReader reader(source_name, diagnostics);
  for (const auto& assignment : overrides) reader.apply_override(root, assignment);
  if (!diagnostics.empty()) throw SceneError(diagnostics.messages());
  Scene scene = reader.read(root);
  if (!diagnostics.empty()) throw SceneError(diagnostics.messages());
  return scene;
}

}  // namespace

namespace {
toml::table parse_toml(const std::string& text, const std::string& source_name) {
  if (const TextPlace at = non_ascii_outside_strings(text); at.line > 0)
    throw SceneError({source_name + ":" + std::to_string(at.line) + ": not valid TOML: a character outside ASCII at "
                      "column " + std::to_string(at.column) + ", outside a string or comment (TOML allows one only "
                      "there: quote the value)"});
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& error) {
    Place place = place_of(error.source(), source_name);
    throw SceneError({place.text() + ": not valid TOML: " + std::string(error.description())});
  }
}
}  // namespace

std::string scene_difference(const std::string& a, const std::string& b, const std::string& name_a,
                             const std::string& name_b, const std::vector<std::string>& ignored) {
  // The bodies: comment lines name the source file, which may move between
  // runs; the keys `ignored` names ("output.checkpoint_interval", or
  // "output.*" for a whole table) are left out of both.
  auto ignored_key = [&](const std::string& table, const std::string& line) {
    const std::string key = line.substr(0, line.find(" = "));
    for (const std::string& k : ignored)
      if (k == table + ".*" || k == table + "." + key) return true;
    return false;
  };
  auto body = [&](const std::string& text) {
    std::istringstream in(text);
    std::string line, out, table;
    while (std::getline(in, line)) {
      if (line.rfind("#", 0) == 0) continue;
      if (line.rfind("[", 0) == 0) table = line.substr(line.find_first_not_of('['), line.find(']') - line.find_first_not_of('['));
      else if (!line.empty() && ignored_key(table, line)) continue;
      out += line + "\n";
    }
    return out;
  };
  std::istringstream ia(body(a)), ib(body(b));
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool ga = static_cast<bool>(std::getline(ia, la)), gb = static_cast<bool>(std::getline(ib, lb));
    if (!ga && !gb) return "";
    if (!ga || !gb || la != lb)
      return "resolved scene line " + std::to_string(line) + ": " + name_a + " has '" + (ga ? la : "(end)") + "', " +
             name_b + " has '" + (gb ? lb : "(end)") + "'";
  }
}

Scene parse_scene_text(const std::string& text, const std::string& source_name,
                       const std::vector<std::string>& overrides) {
  return parse_with_overrides(parse_toml(text, source_name), source_name, overrides);
}

Scene parse_recorded_scene_text(const std::string& text, const std::string& source_name) {
  toml::table root = parse_toml(text, source_name);
  for (const RetiredKey& r : kRetiredKeys)
    if (toml::table* t = root[r.table].as_table()) t->erase(r.key);
  return parse_with_overrides(std::move(root), source_name, {});
}

std::string rewritten_recorded_scene(const std::string& text) {
  try {
    return resolved_scene_toml(parse_recorded_scene_text(text, "the recorded scene"));
  } catch (const SceneError&) {
    return text;
  }
}

Scene parse_scene_file(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw SceneError({path + ": is a directory, not a scene file; give a scene's TOML file (configs/default.toml is "
                             "one)"});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError({path + ": cannot open the scene file (does it exist, is it readable?)"});
  std::ostringstream text;
  text << in.rdbuf();
  // Blank lines and comments alone are no scene: say so rather than list the missing keys.
  std::istringstream lines(text.str());
  std::string line;
  bool any = false;
  while (!any && std::getline(lines, line)) {
    const std::size_t first = line.find_first_not_of(" \t\r");
    any = first != std::string::npos && line[first] != '#';
  }
  if (!any)
    throw SceneError({path + ": the scene file is empty; a scene needs at least [[materials]] and grains or a "
                             "generator (configs/default.toml is one to start from)"});
  return parse_scene_text(text.str(), path, overrides);
}

}  // namespace talus::io
