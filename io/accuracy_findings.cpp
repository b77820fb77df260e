#include "io/accuracy_findings.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace talus::io {

namespace {

const char* const kParameters[] = {"kn_ratio", "safety", "dt_rule", "restitution", "sphero"};

std::string g(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", v);
  return buffer;
}

double number(const toml::table& t, const std::string& key, const std::string& where) {
  const auto v = t[key].value<double>();  // integers too
  if (!v) throw std::runtime_error(where + ": " + key + ": expected a number (rewrite it with study.py report)");
  return *v;
}

std::string text(const toml::table& t, const std::string& key, const std::string& where) {
  const auto v = t[key].value<std::string>();
  if (!v) throw std::runtime_error(where + ": " + key + ": expected a string (rewrite it with study.py report)");
  return *v;
}

// The scene's value of a study parameter; none where the scene has no such
// setting (an explicit dt has no safety factor, a damping ratio no
// restitution).
struct ParameterValue {
  bool known = false;
  double value = 0;
  std::string text;
};

ParameterValue scene_value(const Scene& scene, const Generator& column, const Material& m,
                           const std::string& parameter) {
  ParameterValue p;
  const double d = column.cell_size;
  const double gravity = std::sqrt(scene.gravity[0] * scene.gravity[0] + scene.gravity[1] * scene.gravity[1] +
                                   scene.gravity[2] * scene.gravity[2]);
  if (parameter == "kn_ratio") {
    p = {gravity > 0, m.normal_stiffness / (m.density * gravity * d * d), ""};
  } else if (parameter == "safety") {
    p = {!scene.simulation.dt.has_value(), scene.simulation.safety_factor, ""};
  } else if (parameter == "dt_rule") {
    const TimeStepMass rule = scene.simulation.dt_mass;
    p.known = !scene.simulation.dt.has_value() &&
              (rule != TimeStepMass::Percentile || scene.simulation.dt_mass_percentile == 5.0);
    p.text = rule == TimeStepMass::Lightest ? "min" : rule == TimeStepMass::Mean ? "mean" : "percentile";
  } else if (parameter == "restitution") {
    p = {m.restitution.has_value(), m.restitution.value_or(0.0), ""};
  } else if (parameter == "sphero") {
    p = {d > 0, column.sphero_radius / d, ""};
  }
  return p;
}

bool same(const StudySetting& s, const ParameterValue& p) {
  if (!p.known) return false;
  if (s.parameter == "dt_rule") return s.text == p.text;
  // Within 3 %: the paper's Kn / (rho g d^2) = 1e6 is 1.02e6 with g = 9.81;
  // a knob's values are a factor 1.3 or more apart.
  return std::abs(s.value - p.value) <= 0.03 * std::abs(s.value);
}

std::string value_text(const StudySetting& s) {
  if (s.parameter == "dt_rule")
    return s.text == "min" ? "dt_mass lightest" : s.text == "mean" ? "dt_mass mean" : "dt_mass 5th percentile";
  if (s.parameter == "kn_ratio") return "Kn / (rho g d^2) " + g(s.value);
  if (s.parameter == "safety") return "safety_factor " + g(s.value);
  if (s.parameter == "restitution") return "restitution " + g(s.value);
  return "sphero_radius " + g(s.value) + " d";
}

// The probe's keys are optional (a findings file written before study.py stability has none).
void read_probe(const toml::table& t, const std::string& where, StudySetting& s) {
  if (!t.contains("probed_seeds")) return;
  s.probed_seeds = static_cast<int>(number(t, "probed_seeds", where));
  s.stopped_seeds = static_cast<int>(number(t, "stopped_seeds", where));
  s.probe_duration = number(t, "probe_duration", where);
}

std::string unstable_text(const StudySetting& s) {
  return "unstable in the study: the watchdog stopped " + std::to_string(s.stopped_seeds) + " of " +
         std::to_string(s.probed_seeds) + " seeds within " + g(s.probe_duration) + " s";
}

}  // namespace

std::string accuracy_findings_path(const std::string& source_dir) {
  if (const char* path = std::getenv("TALUS_ACCURACY_FINDINGS")) return path;
  return source_dir + "/bench/accuracy/cpu_scale/findings.toml";
}

std::optional<AccuracyFindings> read_accuracy_findings(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& error) {
    throw std::runtime_error(path + ": not valid TOML: " + std::string(error.description()));
  }
  AccuracyFindings f;
  f.path = path;
  f.scale = text(root, "scale", path);
  f.column_side = number(root, "column_side", path);
  f.column_height = number(root, "column_height", path);
  f.cell_size = number(root, "cell_size", path);
  f.scatter_edge = number(root, "scatter_edge", path);
  f.scatter_vertex = number(root, "scatter_vertex", path);
  const toml::table* reference = root["reference"].as_table();
  if (!reference) throw std::runtime_error(path + ": reference: missing (rewrite it with study.py report)");
  for (const char* parameter : kParameters) {
    StudySetting r;
    r.name = "reference";
    r.knob = r.parameter = parameter;
    if (r.parameter == "dt_rule") r.text = text(*reference, parameter, path + ": reference");
    else r.value = number(*reference, parameter, path + ": reference");
    r.seeds = static_cast<int>(number(*reference, "seeds", path + ": reference"));
    r.steps = number(*reference, "steps", path + ": reference");
    r.core_seconds = number(*reference, "core_seconds", path + ": reference");
    read_probe(*reference, path + ": reference", r);
    f.references.push_back(r);
  }
  if (const toml::array* settings = root["settings"].as_array()) {
    for (std::size_t i = 0; i < settings->size(); ++i) {
      const toml::table* t = settings->get(i)->as_table();
      const std::string where = path + ": settings[" + std::to_string(i) + "]";
      if (!t) throw std::runtime_error(where + ": expected a table");
      StudySetting s;
      s.name = text(*t, "name", where);
      s.knob = text(*t, "knob", where);
      s.parameter = text(*t, "parameter", where);
      if (s.parameter == "dt_rule") s.text = text(*t, "value", where);
      else s.value = number(*t, "value", where);
      s.seeds = static_cast<int>(number(*t, "seeds", where));
      s.steps = number(*t, "steps", where);
      s.core_seconds = number(*t, "core_seconds", where);
      s.edge_change = number(*t, "edge_change", where);
      s.edge_spread = number(*t, "edge_spread", where);
      s.vertex_change = number(*t, "vertex_change", where);
      s.vertex_spread = number(*t, "vertex_spread", where);
      read_probe(*t, where, s);
      f.settings.push_back(s);
    }
  }
  return f;
}

std::string format_study_neighbours(const AccuracyFindings& f, const Scene& scene) {
  const Generator* column = nullptr;
  for (const Generator& gen : scene.generators) {
    if (gen.type != GeneratorType::Column) continue;
    if (column) return "";  // the study ran one column
    column = &gen;
  }
  if (!column) return "";
  const Material* material = nullptr;
  for (const Material& m : scene.materials)
    if (m.name == column->material) material = &m;
  if (!material) return "";
  std::ostringstream lines;
  for (const StudySetting& reference : f.references) {
    const ParameterValue here = scene_value(scene, *column, *material, reference.parameter);
    // The reference and the knob's settings, cheapest (fewest steps) first.
    std::vector<StudySetting> axis{reference};
    for (const StudySetting& s : f.settings)
      if (s.parameter == reference.parameter) axis.push_back(s);
    std::sort(axis.begin(), axis.end(), [](const StudySetting& a, const StudySetting& b) { return a.steps < b.steps; });
    const auto at = std::find_if(axis.begin(), axis.end(), [&](const StudySetting& s) { return same(s, here); });
    if (at == axis.end() || axis.size() < 2) continue;
    const auto describe = [&](const StudySetting& s) {
      const double ratio = s.steps / at->steps;
      std::string out = value_text(s) + ": " + (ratio < 1 ? g(1 / ratio) + "x fewer" : g(ratio) + "x more") +
                        " steps, ";
      // A setting the watchdog stopped buys nothing, whatever the run-out of its other seeds.
      if (s.stopped_seeds > 0) return out + unstable_text(s);
      out += "R_inf ";
      if (s.name == "reference") return out + "the reference's";
      return out + "edge " + (s.edge_change >= 0 ? "+" : "") + g(s.edge_change) + " +- " + g(s.edge_spread) +
             " %, vertex " + (s.vertex_change >= 0 ? "+" : "") + g(s.vertex_change) + " +- " + g(s.vertex_spread) +
             " % from the reference";
    };
    lines << "           " << value_text(*at) << (at->name == "reference" ? " (the study's reference)" : "")
          << (at->stopped_seeds > 0 ? " (" + unstable_text(*at) + ")" : "") << ": ";
    lines << "cheaper " << (at != axis.begin() ? describe(*(at - 1)) : std::string("none in the study"));
    lines << "; dearer " << (at + 1 != axis.end() ? describe(*(at + 1)) : std::string("none in the study")) << "\n";
  }
  if (lines.str().empty()) return "";
  return "study      settings the accuracy-cost study covered (" + f.scale + " scale: a column " +
         g(100 * f.column_side) + " x " + g(100 * f.column_height) + " cm of d = " + g(1000 * f.cell_size) +
         " mm, " + std::to_string(f.references.front().seeds) + " seeds, run-out scatter over seeds " +
         g(f.scatter_edge) + " % edge, " + g(f.scatter_vertex) + " % vertex; bench/accuracy/README.md):\n" +
         lines.str();
}

}  // namespace talus::io
