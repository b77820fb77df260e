#include "io/cost_model.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/json.hpp"
#include "io/progress.hpp"

namespace talus::io {

std::string cost_model_path(const std::string& source_dir) {
  const char* path = std::getenv("TALUS_COST_MODEL");
  if (path && *path) return path;
  return source_dir + "/bench/cost_model.toml";
}

std::vector<CostMeasurement> read_cost_model(const std::string& path) {
  std::vector<CostMeasurement> out;
  if (!std::filesystem::exists(path)) return out;
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& error) {
    std::ostringstream what;
    what << path << ":" << error.source().begin.line << ": " << error.description()
         << " (a file of [[measurement]] tables that talus bench --record-cost writes)";
    throw std::runtime_error(what.str());
  }
  const toml::array* entries = root["measurement"].as_array();
  if (!entries) return out;
  for (std::size_t i = 0; i < entries->size(); ++i) {
    const toml::table* t = (*entries)[i].as_table();
    const std::string where = path + ": measurement[" + std::to_string(i) + "]";
    if (!t) throw std::runtime_error(where + " is not a table");
    CostMeasurement m;
    auto text = [&](const char* key, std::string& into, bool required) {
      if (const auto v = (*t)[key].value<std::string>())
        into = *v;
      else if (required)
        throw std::runtime_error(where + ": " + key + " (a string) is missing");
    };
    text("device", m.device, true);
    text("backend", m.backend, true);
    text("family", m.family, true);
    text("scene", m.scene, false);
    text("scene_hash", m.scene_hash, false);
    text("commit", m.commit, false);
    text("date", m.date, false);
    const auto threads = (*t)["threads"].value<std::int64_t>();
    const auto grains = (*t)["grains"].value<std::int64_t>();
    const auto rate = (*t)["particle_steps_per_second"].value<double>();
    if (!threads || *threads < 1 || !grains || *grains < 1 || !rate || !(*rate > 0))
      throw std::runtime_error(where + ": threads, grains (whole numbers >= 1) and particle_steps_per_second (> 0) "
                                       "are needed");
    m.threads = *threads;
    m.grains = *grains;
    m.particle_steps_per_second = *rate;
    m.mid_flow = (*t)["mid_flow"].value_or(false);
    out.push_back(m);
  }
  return out;
}

void append_cost_measurement(const std::string& path, const CostMeasurement& m) {
  const bool fresh = !std::filesystem::exists(path);
  std::ofstream out(path, std::ios::app);
  if (!out) throw std::runtime_error("cannot open " + path + " to append a measurement");
  if (fresh)
    out << "# Measurements of talus bench (talus bench --record-cost appends one): the cost model of\n"
           "# talus inspect and talus run (io/cost_model.hpp).\n";
  // JSON strings are TOML basic strings.
  out << "\n[[measurement]]\n"
      << "device = " << json_string(m.device) << "\nbackend = " << json_string(m.backend)
      << "\nthreads = " << m.threads << "\nfamily = " << json_string(m.family) << "\ngrains = " << m.grains
      << "\nparticle_steps_per_second = " << m.particle_steps_per_second << "\nmid_flow = "
      << (m.mid_flow ? "true" : "false") << "\nscene = " << json_string(m.scene)
      << "\nscene_hash = " << json_string(m.scene_hash) << "\ncommit = " << json_string(m.commit)
      << "\ndate = " << json_string(m.date) << "\n";
  if (!out) throw std::runtime_error("cannot write to " + path);
}

namespace {

bool host_backend(const std::string& backend) {
  return backend == "OpenMP" || backend == "Serial" || backend == "Threads";
}

}  // namespace

CostPrediction predict_cost(const std::vector<CostMeasurement>& measurements, const std::string& device,
                            const std::string& backend, std::int64_t threads, const std::string& family,
                            std::int64_t grains, std::int64_t steps) {
  struct Rate {
    double rate;
    std::int64_t grains;
    bool scaled;
  };
  std::vector<Rate> same, near;
  for (const CostMeasurement& m : measurements) {
    if (m.device != device || m.backend != backend || m.family != family) continue;
    if (!host_backend(backend) && m.threads != threads) continue;  // another card model's share of it
    const bool scaled = m.threads != threads;
    const Rate r{m.particle_steps_per_second * (scaled ? double(threads) / double(m.threads) : 1.0), m.grains, scaled};
    same.push_back(r);
    const double ratio = double(m.grains) / double(std::max<std::int64_t>(grains, 1));
    if (ratio <= 4 && ratio >= 0.25) near.push_back(r);
  }
  CostPrediction p;
  const std::vector<Rate>& used = near.empty() ? same : near;
  if (used.empty()) return p;
  p.known = true;
  p.extrapolated = near.empty();
  p.measurements = static_cast<int>(used.size());
  p.rate_low = p.rate_high = used.front().rate;
  p.grains_low = p.grains_high = used.front().grains;
  for (const Rate& r : used) {
    p.rate_low = std::min(p.rate_low, r.rate);
    p.rate_high = std::max(p.rate_high, r.rate);
    p.grains_low = std::min(p.grains_low, r.grains);
    p.grains_high = std::max(p.grains_high, r.grains);
    p.thread_scaled = p.thread_scaled || r.scaled;
  }
  const double work = double(steps) * double(grains);
  p.low_seconds = work / p.rate_high;
  p.high_seconds = work / p.rate_low;
  return p;
}

std::string format_cost(const CostPrediction& p, std::int64_t steps, bool at_most, const std::string& device,
                        const std::string& backend, const std::string& family, const std::string& path) {
  std::ostringstream out;
  out.precision(3);
  if (!p.known) {
    out << "no talus bench measurement of " << family << " on " << device << " (" << backend << ") in " << path
        << ": `talus bench SCENE --record-cost` adds one";
    return out.str();
  }
  const std::string low = format_duration(p.low_seconds), high = format_duration(p.high_seconds);
  out << (low == high ? "about " + low : low + " to " + high) << " for " << (at_most ? "at most " : "") << steps << " steps, from " << p.measurements
      << " talus bench measurement" << (p.measurements > 1 ? "s" : "") << " of " << family << " at "
      << p.grains_low;
  if (p.grains_high != p.grains_low) out << " to " << p.grains_high;
  out << " grains on this device (" << p.rate_low;
  if (p.rate_high != p.rate_low) out << " to " << p.rate_high;
  out << " particle-steps/s" << (p.thread_scaled ? ", scaled to this thread count" : "") << ")"
      << (p.extrapolated ? "; extrapolated: none within a factor 4 of this grain count" : "");
  return out.str();
}

}  // namespace talus::io
