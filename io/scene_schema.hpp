#pragma once
// The one table of scene keys. The parser (scene_parser.cpp), the resolved
// scene writer (scene_writer.cpp) and the key reference (scene_reference.cpp,
// io/scene_reference.md) all read it, so they cannot disagree.
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "io/scene.hpp"

namespace talus::io::schema {

enum class ValueKind {
  Real,         // a number (TOML integer or float)
  RealOrAuto,   // a number or the string "auto"
  Integer,
  Boolean,      // true or false (held as the text "true" or "false", which conditions name)
  String,       // free text, or one of `choices` when given
  Vector2,      // [x, y]
  Vector3,      // [x, y, z]
  Quaternion,   // [w, x, y, z]
  StringList,   // ["a", "b"], each one of `choices`
  Vector2List,  // [[x, y], ...]
  Vector3List,  // [[x, y, z], ...]
};

// A checked value of one key, in the form its kind implies.
struct Value {
  double real = 0.0;
  bool is_auto = false;  // RealOrAuto given as "auto"
  std::int64_t integer = 0;
  std::string text;                         // String, Boolean
  std::vector<double> numbers;              // Vector2, Vector3, Quaternion
  std::vector<std::string> texts;           // StringList
  std::vector<std::vector<double>> points;  // Vector2List, Vector3List
};

struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_inclusive = true;
  bool max_inclusive = true;
  bool active() const { return min != -std::numeric_limits<double>::infinity() || max != std::numeric_limits<double>::infinity(); }
  bool contains(double v) const {
    return (min_inclusive ? v >= min : v > min) && (max_inclusive ? v <= max : v < max);
  }
  std::string text() const;  // "(0, inf)", "[0, 1)"
};

enum class Presence {
  Required,  // must be given (where its condition holds)
  Default,   // `default_value` when absent
  Derived,   // computed from other keys when absent (see `default_doc`)
  Optional,  // may be absent; its table's check says what combinations are allowed
};

// Which element of the Scene a key lives in: the table's element index
// (0 for plain tables) is passed to every accessor.
struct KeySpec {
  std::string key;
  ValueKind kind = ValueKind::Real;
  std::string unit;  // "m", "kg/m^3", "-" for dimensionless, "" for text
  Presence presence = Presence::Required;
  std::optional<Value> default_value;
  std::string default_doc;  // how the default reads in the reference (Derived/Optional)
  Range range;              // of the number, or of every component of a vector
  std::size_t min_count = 0;  // lists: at least this many entries
  std::vector<std::string> choices;
  // The key applies only where the table's `condition_key` applies and has
  // one of these values; the condition key comes earlier in the table.
  std::string condition_key;
  std::vector<std::string> condition_values;
  std::string description;
  std::function<void(Scene&, std::size_t, const Value&)> set;
  // nullopt: not set (Optional keys), or the key does not apply to the element.
  std::function<std::optional<Value>(const Scene&, std::size_t)> get;
};

// Errors and their places, collected so that one run reports all of them.
struct Place {
  std::string file;
  std::size_t line = 0;  // 0: no line (a default or the scene as a whole)
  std::string text() const;
};

class Diagnostics {
 public:
  void error(const Place& place, const std::string& key_path, const std::string& message);
  bool empty() const { return messages_.empty(); }
  const std::vector<std::string>& messages() const { return messages_; }

 private:
  std::vector<std::string> messages_;
};

// What a table's check sees: the element, where it was written and which keys the file gave.
struct TableContext {
  Scene& scene;
  std::size_t index;
  std::string path;  // "materials[0]"
  Place place;
  const std::set<std::string>& given;
  Diagnostics& diagnostics;
};

struct TableSpec {
  std::string name;  // "simulation", "materials"
  bool is_array = false;
  std::string description;
  std::vector<KeySpec> keys;
  std::function<std::size_t(const Scene&)> count;  // arrays: elements in the scene
  std::function<void(Scene&)> append;              // arrays: add a default element
  // Derived defaults and checks that involve several keys of one element.
  std::function<void(TableContext&)> resolve;

  const KeySpec* find(const std::string& key) const;
  std::vector<std::string> key_names() const;
};

// Every table of a scene, in the order the reference and the writer use.
const std::vector<TableSpec>& scene_tables();
// Top-level keys that are not tables (gravity).
const std::vector<KeySpec>& root_keys();

// Human text for a kind and its choices: "a number", "one of \"a\", \"b\"".
std::string describe_kind(const KeySpec& spec);
// Levenshtein distance, for "did you mean" suggestions.
std::size_t edit_distance(const std::string& a, const std::string& b);
// The candidate nearest to `word` ("" if there is none).
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);
// Value of a key as TOML text (shortest round-trip numbers).
std::string to_toml(const KeySpec& spec, const Value& value);
std::string format_real(double value);    // always a TOML float ("2.0")
std::string format_number(double value);  // shortest round-trip text ("2", "1e-6")

// Checks that involve several tables (material references, names, geometry);
// run after every table has been read and resolved.
// `places` maps an element path ("materials[1]", "grains[0]") to where it was written.
void check_scene(const Scene& scene, const std::map<std::string, Place>& places, Diagnostics& diagnostics);

}  // namespace talus::io::schema
