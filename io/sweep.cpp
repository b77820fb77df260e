// Sweep files, their expansion and the sweep directory's manifest.
#include "io/sweep.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "io/atomic_file.hpp"
#include "io/scene_schema.hpp"
#include "io/toml_text.hpp"

namespace talus::io {

namespace {

namespace fs = std::filesystem;

std::string at(const std::string& file, const toml::source_region& where) {
  return file + " line " + std::to_string(where.begin.line);
}

// A value of an axis, a seed or a set entry as the TOML text --set takes.
std::string value_text(const toml::node& node, const std::string& where) {
  if (const auto* v = node.as_floating_point()) return schema::format_number(v->get());
  if (const auto* v = node.as_integer()) return std::to_string(v->get());
  if (const auto* v = node.as_boolean()) return v->get() ? "true" : "false";
  if (const auto* v = node.as_string()) {
    std::string quoted = "\"";
    for (char c : v->get()) quoted += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    return quoted + "\"";
  }
  if (const auto* a = node.as_array()) {
    std::string out = "[";
    for (std::size_t i = 0; i < a->size(); ++i) out += (i ? ", " : "") + value_text(*a->get(i), where);
    return out + "]";
  }
  throw SweepError(where + ": a value must be a number, a string, a boolean or an array of them");
}

// The form of a value inside a run id: letters, digits, '.', '-' and '_' only.
std::string id_part(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '_')
      out += c;
    else if (c == ',' || c == ' ')
      out += out.empty() || out.back() == '_' ? "" : "_";
  }
  return out;
}

void refuse_unknown_keys(const toml::table& table, const std::vector<std::string>& known, const std::string& file,
                         const std::string& where_table) {
  for (const auto& [key, node] : table) {
    const std::string name(key.str());
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    const std::string near = schema::nearest(name, known);
    std::string list;
    for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
    throw SweepError(at(file, node.source()) + ": unknown key '" + name + "' in " + where_table +
                     (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; the keys: " + list);
  }
}

std::string required_string(const toml::table& table, const std::string& key, const std::string& file,
                            const std::string& where_table) {
  const toml::node* node = table.get(key);
  if (!node) throw SweepError(at(file, table.source()) + ": " + where_table + " needs '" + key + "'");
  const auto* s = node->as_string();
  if (!s || s->get().empty())
    throw SweepError(at(file, node->source()) + ": '" + key + "' in " + where_table + " must be a non-empty string");
  return s->get();
}

std::vector<std::string> value_list(const toml::node& node, const std::string& file, const std::string& what) {
  const auto* array = node.as_array();
  if (!array || array->empty())
    throw SweepError(at(file, node.source()) + ": '" + what + "' must be a non-empty array");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < array->size(); ++i) out.push_back(value_text(*array->get(i), at(file, node.source())));
  return out;
}

SweepSeries read_series(const toml::table& table, std::size_t index, const SweepFile& sweep) {
  const std::string& file = sweep.path;
  const std::string where = "[[series]] " + std::to_string(index + 1);
  refuse_unknown_keys(table, {"name", "scene", "set", "seeds", "axis"}, file, where);
  SweepSeries s;
  s.line = static_cast<int>(table.source().begin.line);
  s.name = required_string(table, "name", file, where);
  if (id_part(s.name) != s.name)
    throw SweepError(at(file, table.get("name")->source()) + ": series name '" + s.name +
                     "' may hold only letters, digits, '.', '-' and '_' (it starts the run ids)");
  s.scene = required_string(table, "scene", file, "series '" + s.name + "'");
  const fs::path scene(s.scene);
  s.scene_path = scene.is_absolute() ? scene.string() : (fs::path(file).parent_path() / scene).lexically_normal().string();
  std::error_code ec;
  if (!fs::is_regular_file(s.scene_path, ec))
    throw SweepError(at(file, table.get("scene")->source()) + ": series '" + s.name + "' names the scene '" + s.scene +
                     "', which is no file (" + s.scene_path + "; a scene path is relative to the sweep file)");
  if (const toml::node* set = table.get("set")) {
    const auto* array = set->as_array();
    if (!array) throw SweepError(at(file, set->source()) + ": 'set' must be an array of \"key=value\" strings");
    for (std::size_t i = 0; i < array->size(); ++i) {
      const auto* entry = array->get(i)->as_string();
      if (!entry || entry->get().find('=') == std::string::npos)
        throw SweepError(at(file, set->source()) + ": 'set' entry " + std::to_string(i + 1) +
                         " must be a string \"key=value\", as --set takes");
      s.set.push_back(entry->get());
    }
  }
  if (const toml::node* seeds = table.get("seeds")) {
    s.seeds = value_list(*seeds, file, "seeds");
    for (const auto& v : s.seeds)
      if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos)
        throw SweepError(at(file, seeds->source()) + ": 'seeds' must hold whole numbers of 0 or more");
  }
  if (const toml::node* axes = table.get("axis")) {
    const auto* array = axes->as_array();
    if (!array || !array->is_array_of_tables())
      throw SweepError(at(file, axes->source()) + ": 'axis' must be an array of tables ([[series.axis]])");
    std::set<std::string> labels;
    for (std::size_t i = 0; i < array->size(); ++i) {
      const toml::table& t = *array->get(i)->as_table();
      const std::string where_axis = "series '" + s.name + "' [[series.axis]] " + std::to_string(i + 1);
      refuse_unknown_keys(t, {"key", "label", "values"}, file, where_axis);
      SweepAxis a;
      a.line = static_cast<int>(t.source().begin.line);
      a.key = required_string(t, "key", file, where_axis);
      a.label = t.get("label") ? required_string(t, "label", file, where_axis) : a.key.substr(a.key.rfind('.') + 1);
      if (id_part(a.label) != a.label)
        throw SweepError(at(file, t.source()) + ": the label '" + a.label + "' of " + where_axis +
                         " may hold only letters, digits, '.', '-' and '_' (it is part of the run ids)");
      if (!labels.insert(a.label).second)
        throw SweepError(at(file, t.source()) + ": two axes of series '" + s.name + "' have the label '" + a.label +
                         "'; give one a 'label' of its own");
      const toml::node* values = t.get("values");
      if (!values) throw SweepError(at(file, t.source()) + ": " + where_axis + " needs 'values'");
      a.values = value_list(*values, file, "values");
      s.axes.push_back(std::move(a));
    }
  }
  return s;
}

std::string without_comments(const std::string& text) {
  std::istringstream in(text);
  std::string line, out;
  while (std::getline(in, line)) {
    const std::size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos || line[first] == '#') continue;
    out += line + "\n";
  }
  return out;
}

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream in(line);
  while (std::getline(in, field, separator)) fields.push_back(field);
  if (!line.empty() && line.back() == separator) fields.emplace_back();
  return fields;
}

// Tabs and newlines cannot be inside a field of the table.
std::string field(std::string text) {
  std::replace(text.begin(), text.end(), '\t', ' ');
  std::replace(text.begin(), text.end(), '\n', ' ');
  std::replace(text.begin(), text.end(), '\r', ' ');
  return text;
}

const char* const kManifestHeader = "id\tseries\tstate\tgrains\tsteps\tpredicted_seconds\tscene_hash\toverrides\treason";

RunState parse_state(const std::string& name, const std::string& where) {
  for (RunState s : {RunState::Pending, RunState::Running, RunState::Stopped, RunState::Done, RunState::Failed})
    if (state_name(s) == name) return s;
  throw SweepError(where + ": unknown run state '" + name + "'");
}

}  // namespace

SweepFile read_sweep_file(const std::string& path) {
  SweepFile sweep;
  sweep.path = path;
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  if (fs::is_directory(path, ec) || !in)
    throw SweepError(path + ": cannot open the sweep file (give a sweep's TOML file; configs/sweeps/ has some)");
  std::ostringstream text;
  text << in.rdbuf();
  sweep.text = text.str();
  toml::table root;
  if (const TextPlace place = non_ascii_outside_strings(sweep.text); place.line > 0)
    throw SweepError(path + " line " + std::to_string(place.line) + ": not valid TOML: a character outside ASCII at "
                     "column " + std::to_string(place.column) + ", outside a string or comment (quote the value)");
  try {
    root = toml::parse(sweep.text, path);
  } catch (const toml::parse_error& error) {
    throw SweepError(at(path, error.source()) + ": not valid TOML: " + std::string(error.description()));
  }
  refuse_unknown_keys(root, {"description", "series"}, path, "the sweep file");
  if (const toml::node* d = root.get("description")) {
    if (!d->as_string()) throw SweepError(at(path, d->source()) + ": 'description' must be a string");
    sweep.description = d->as_string()->get();
  }
  const toml::node* series = root.get("series");
  if (!series || !series->as_array() || !series->as_array()->is_array_of_tables() || series->as_array()->empty())
    throw SweepError(path + ": a sweep needs at least one [[series]] (with name, scene and [[series.axis]] tables)");
  std::set<std::string> names;
  const auto& array = *series->as_array();
  for (std::size_t i = 0; i < array.size(); ++i) {
    SweepSeries s = read_series(*array.get(i)->as_table(), i, sweep);
    if (!names.insert(s.name).second)
      throw SweepError(path + " line " + std::to_string(s.line) + ": two series are named '" + s.name + "'");
    sweep.series.push_back(std::move(s));
  }
  // Ids must be unique across series too (a name may end like another's id).
  std::set<std::string> ids;
  for (const SweepRun& run : expand_sweep(sweep))
    if (!ids.insert(run.id).second)
      throw SweepError(run.where + ": two runs would have the id '" + run.id +
                       "' (two equal values on an axis, or series names that overlap)");
  return sweep;
}

std::vector<SweepRun> expand_sweep(const SweepFile& sweep) {
  std::vector<SweepRun> runs;
  for (const SweepSeries& s : sweep.series) {
    std::vector<std::size_t> index(s.axes.size(), 0);
    const std::vector<std::string> seeds = s.seeds.empty() ? std::vector<std::string>{""} : s.seeds;
    while (true) {
      for (const std::string& seed : seeds) {
        SweepRun run;
        run.series = s.name;
        run.scene_path = s.scene_path;
        run.where = sweep.path + " line " + std::to_string(s.line) + " (series " + s.name + ")";
        run.overrides = s.set;
        run.id = s.name;
        for (std::size_t a = 0; a < s.axes.size(); ++a) {
          const std::string& value = s.axes[a].values[index[a]];
          run.overrides.push_back(s.axes[a].key + "=" + value);
          run.id += "_" + s.axes[a].label + id_part(value);
        }
        if (!seed.empty()) {
          run.overrides.push_back("simulation.seed=" + seed);
          run.id += "_seed" + seed;
        }
        runs.push_back(std::move(run));
      }
      // Odometer: the last axis turns fastest.
      std::size_t a = s.axes.size();
      while (a > 0 && ++index[a - 1] == s.axes[a - 1].values.size()) index[--a] = 0;
      if (a == 0) break;
    }
  }
  return runs;
}

std::string state_name(RunState state) {
  switch (state) {
    case RunState::Pending: return "pending";
    case RunState::Running: return "running";
    case RunState::Stopped: return "stopped";
    case RunState::Done: return "done";
    case RunState::Failed: return "failed";
  }
  return "pending";
}

std::string sweep_copy_path(const std::string& dir) { return (fs::path(dir) / "sweep.toml").string(); }
std::string manifest_path(const std::string& dir) { return (fs::path(dir) / "manifest.tsv").string(); }
std::string run_scene_path(const std::string& dir, const std::string& id) {
  return (fs::path(dir) / "scenes" / (id + ".toml")).string();
}
std::string run_directory(const std::string& dir, const std::string& id) {
  return (fs::path(dir) / "runs" / id).string();
}
std::string run_log_path(const std::string& dir, const std::string& id) {
  return (fs::path(dir) / "logs" / (id + ".log")).string();
}
std::string run_state_path(const std::string& dir, const std::string& id) {
  return (fs::path(dir) / "state" / id).string();
}

bool check_sweep_directory(const std::string& dir, const SweepFile& sweep) {
  std::ifstream in(sweep_copy_path(dir), std::ios::binary);
  if (!in) {
    std::error_code ec;
    if (fs::exists(manifest_path(dir), ec))
      throw SweepError(dir + ": holds a manifest but no sweep.toml; it is no sweep directory talus made (give --out "
                             "a new directory)");
    return false;
  }
  std::ostringstream text;
  text << in.rdbuf();
  const std::string a = without_comments(text.str()), b = without_comments(sweep.text);
  if (a == b) return true;
  std::istringstream la(a), lb(b);
  std::string line_a, line_b;
  int n = 0;
  while (true) {
    const bool more_a = static_cast<bool>(std::getline(la, line_a)), more_b = static_cast<bool>(std::getline(lb, line_b));
    ++n;
    if (!more_a) line_a = "(end of file)";
    if (!more_b) line_b = "(end of file)";
    if (line_a != line_b || !more_a || !more_b) break;
  }
  throw SweepError(dir + " was made from another sweep file: " + sweep_copy_path(dir) + " has '" + line_a +
                   "' where " + sweep.path + " has '" + line_b + "' (line " + std::to_string(n) +
                   ", comments aside); give --out a new directory, or run the sweep file of " + sweep_copy_path(dir));
}

void write_manifest(const std::string& dir, const std::vector<ManifestEntry>& entries) {
  std::ostringstream out;
  out << kManifestHeader << "\n";
  for (const ManifestEntry& e : entries) {
    std::string overrides;
    for (const auto& o : e.overrides) overrides += (overrides.empty() ? "" : " ") + o;
    out << field(e.id) << "\t" << field(e.series) << "\t" << state_name(e.state) << "\t" << e.grains << "\t"
        << e.steps << "\t" << (e.predicted_seconds < 0 ? std::string("unknown") : schema::format_number(e.predicted_seconds))
        << "\t" << e.scene_hash << "\t" << field(overrides) << "\t" << field(e.reason) << "\n";
  }
  write_text_atomically(manifest_path(dir), out.str());
}

std::vector<ManifestEntry> read_manifest(const std::string& dir) {
  const std::string path = manifest_path(dir);
  std::ifstream in(path);
  if (!in)
    throw SweepError(path + ": no manifest; " + dir + " is no sweep directory (talus sweep run SWEEP --out " + dir +
                     " makes one)");
  std::string line;
  if (!std::getline(in, line) || line != kManifestHeader)
    throw SweepError(path + " line 1: not a talus sweep manifest (its header is not '" + std::string(kManifestHeader) +
                     "')");
  std::vector<ManifestEntry> entries;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    const std::string where = path + " line " + std::to_string(n);
    const std::vector<std::string> f = split(line, '\t');
    if (f.size() != 9) throw SweepError(where + ": " + std::to_string(f.size()) + " fields, the manifest has 9");
    ManifestEntry e;
    e.id = f[0];
    e.series = f[1];
    e.state = parse_state(f[2], where);
    try {
      e.grains = std::stoll(f[3]);
      e.steps = std::stoll(f[4]);
      e.predicted_seconds = f[5] == "unknown" ? -1.0 : std::stod(f[5]);
    } catch (const std::exception&) {
      throw SweepError(where + ": grains, steps or predicted_seconds is not a number");
    }
    e.scene_hash = f[6];
    std::istringstream overrides(f[7]);
    for (std::string o; overrides >> o;) e.overrides.push_back(o);
    e.reason = f[8];
    entries.push_back(std::move(e));
  }
  return entries;
}

StateRecord read_run_state(const std::string& dir, const std::string& id) {
  StateRecord record;
  std::ifstream in(run_state_path(dir, id));
  std::string line;
  if (!in || !std::getline(in, line)) return record;
  const std::size_t tab = line.find('\t');
  record.state = parse_state(line.substr(0, tab), run_state_path(dir, id));
  if (tab != std::string::npos) record.reason = line.substr(tab + 1);
  return record;
}

void write_run_state(const std::string& dir, const std::string& id, RunState state, const std::string& reason) {
  fs::create_directories(fs::path(run_state_path(dir, id)).parent_path());
  write_text_atomically(run_state_path(dir, id), state_name(state) + "\t" + field(reason) + "\n");
}

std::vector<ManifestEntry> refresh_manifest(const std::string& dir) {
  std::vector<ManifestEntry> entries = read_manifest(dir);
  for (ManifestEntry& e : entries) {
    const StateRecord r = read_run_state(dir, e.id);
    e.state = r.state;
    e.reason = r.reason;
  }
  return entries;
}

std::string state_counts(const std::vector<ManifestEntry>& entries) {
  std::map<RunState, int> count;
  for (const ManifestEntry& e : entries) ++count[e.state];
  std::string out = std::to_string(entries.size()) + (entries.size() == 1 ? " run:" : " runs:");
  bool first = true;
  for (RunState s : {RunState::Done, RunState::Running, RunState::Stopped, RunState::Pending, RunState::Failed}) {
    if (!count[s]) continue;
    out += (first ? " " : ", ") + std::to_string(count[s]) + " " + state_name(s);
    first = false;
  }
  return out;
}

}  // namespace talus::io
