#include "io/bench.hpp"

#include <Kokkos_Core.hpp>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iomanip>
#include <sstream>

#include "core/allocation_tracker.hpp"
#include "core/kernel_timer.hpp"
#include "io/json.hpp"
#include "io/progress.hpp"
#include "io/run_engine.hpp"
#include "io/scene_parser.hpp"
#include "io/scene_schema.hpp"
#include "kernels/backend_info.hpp"
#include "kernels/config.hpp"

namespace talus::io {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Peak resident set of this process so far (Linux reports KiB).
double host_peak_bytes() {
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
  return static_cast<double>(usage.ru_maxrss) * 1024.0;
}

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

// Steps in chunks so that a progress line and a stop request are seen; a
// chunk boundary costs nothing the step does not do anyway.
// Returns false when stop() ended it early; `done` says how many ran.
bool step_window(RunEngine& sim, std::int64_t steps, const BenchOptions& options, ProgressReporter* progress,
                 std::int64_t& done) {
  const std::int64_t chunk = std::max<std::int64_t>(1, std::min<std::int64_t>(steps / 20, 2000));
  done = 0;
  while (done < steps) {
    if (options.stop && options.stop()) return false;
    const std::int64_t n = std::min(chunk, steps - done);
    sim.run_steps(n);
    done += n;
    if (progress) progress->update(sim.time(), sim.step_count());
  }
  return true;
}

std::string json_number(double x) {
  if (!std::isfinite(x)) return "null";
  std::ostringstream out;
  out << std::setprecision(10) << x;
  return out.str();
}

std::string mib(double bytes) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(bytes < 10 * 1048576.0 ? 2 : 1) << bytes / 1048576.0 << " MiB";
  return out.str();
}

std::string kib(double bytes) {
  std::ostringstream out;
  out << std::fixed << std::setprecision(1) << bytes / 1024.0 << " KiB";
  return out.str();
}

}  // namespace

BenchResult run_bench(const Scene& scene, const BuiltScene& built, const BenchOptions& options) {
  BenchResult r;
  r.scene_file = options.scene_file;
  r.scene_hash = scene_hash(scene);
  r.backend = default_execution_space();
  r.device = device_name();
  r.host_cpu = host_cpu_name();
  r.threads = ExecSpace().concurrency();
  r.precision = sizeof(Real) == 8 ? "double" : "single";
  r.talus_version = options.talus_version;
  r.commit = options.commit;
  r.kokkos_version = kokkos_version();
  r.date = utc_now();
  r.device_space = ExecSpace::memory_space::name();
  r.device_total_bytes = device_memory().total;

  AllocationTracker memory;
  memory.start();
  RunEngine sim(scene, built);
  r.grains = sim.grain_count();
  r.shapes = static_cast<std::int64_t>(built.shapes.size());
  r.physics = sim.physics_name();
  r.polyhedra = sim.physics_name().rfind("polyhedra", 0) == 0;
  r.dt = sim.time_step();
  if (options.from) {
    const Checkpoint& c = *options.from;
    const std::string head = options.from_path + ": cannot bench from it: ";
    const std::string difference =
        scene_difference(rewritten_recorded_scene(c.text("scene")), resolved_scene_toml(scene), "the checkpoint",
                         "this scene");
    if (!difference.empty())
      throw CheckpointError(head + "it was written for another scene (" + difference +
                            "); give the scene file and --set overrides of the run that wrote it");
    if (c.real("dt") != r.dt)
      throw CheckpointError(head + "its dt " + schema::format_number(c.real("dt")) + " s differs from this scene's " +
                            schema::format_number(r.dt) + " s");
    try {
      sim.import_state(engine_state_of(c), c.integer("step"));
    } catch (const std::runtime_error& error) {
      throw CheckpointError(head + error.what());
    }
    r.from_checkpoint = options.from_path;
  }
  r.start_step = sim.step_count();
  r.start_time = sim.time();

  const std::int64_t total = options.warmup + options.steps + options.profile_steps;
  std::unique_ptr<ProgressReporter> progress;
  if (options.progress)
    progress = std::make_unique<ProgressReporter>(*options.progress, options.terminal,
                                                  r.start_time + static_cast<double>(total) * r.dt, false);
  std::int64_t done = 0;
  r.warmup = options.warmup;
  if (!step_window(sim, options.warmup, options, progress.get(), done)) r.stopped_early = true;

  if (!r.stopped_early) {
    const long rebuilds0 = sim.pair_list_rebuilds();
    const ContactWork work0 = sim.contact_work();
    Kokkos::fence();
    const auto t0 = std::chrono::steady_clock::now();
    r.stopped_early = !step_window(sim, options.steps, options, progress.get(), done);
    Kokkos::fence();
    r.wall_seconds = seconds_since(t0);
    r.steps = done;
    if (done > 0) {
      const ContactWork work = sim.contact_work();
      const double n = static_cast<double>(done);
      r.seconds_per_step = r.wall_seconds / n;
      r.particle_steps_per_second = static_cast<double>(r.grains) * n / r.wall_seconds;
      r.rebuilds_per_step = static_cast<double>(sim.pair_list_rebuilds() - rebuilds0) / n;
      r.feature_listings_per_step = static_cast<double>(work.feature_listings - work0.feature_listings) / n;
      r.exact_evaluations_per_step = static_cast<double>(work.exact_evaluations - work0.exact_evaluations) / n;
    }
  }
  const EnergyReport energy = sim.energy();
  const double grains = static_cast<double>(std::max<std::int64_t>(r.grains, 1));
  r.candidate_pairs_per_grain = sim.candidate_pairs() / grains;
  const ContactWork listing = sim.contact_work();
  r.listed_feature_pairs_per_grain = static_cast<double>(listing.listed_feature_pairs) / grains;
  r.feature_pair_slots_per_grain = static_cast<double>(listing.feature_pair_slots) / grains;
  r.feature_pair_growths = listing.feature_pair_growths;
  r.spring_records_per_pair = listing.spring_records_per_pair;
  r.spring_growths = listing.spring_growths;
  r.touching_pairs_per_grain = 2.0 * energy.pair_contacts / grains;
  r.wall_contacts_per_grain = energy.wall_contacts / grains;
  r.kinetic_energy = energy.kinetic();
  r.max_overlap = energy.max_overlap;

  if (!r.stopped_early && options.profile_steps > 0) {
    KernelTimer timer;
    timer.start();
    const auto t0 = std::chrono::steady_clock::now();
    r.stopped_early = !step_window(sim, options.profile_steps, options, progress.get(), done);
    Kokkos::fence();
    const double seconds = seconds_since(t0);
    timer.stop();
    r.profile_steps = done;
    if (done > 0) {
      const double n = static_cast<double>(done);
      r.profiled_seconds_per_step = seconds / n;
      std::vector<KernelShare> regions;
      for (const KernelTime& t : timer.times()) {
        KernelShare k{t.name, t.seconds / n, static_cast<double>(t.calls) / n, t.seconds / seconds, t.region};
        (t.region ? regions : r.kernels).push_back(k);
      }
      r.kernels.insert(r.kernels.end(), regions.begin(), regions.end());
    }
  }
  if (progress) progress->finish(sim.time(), sim.step_count(), r.stopped_early ? "stopped early" : "done");

  memory.stop();
  r.device_peak_bytes = static_cast<double>(memory.peak_bytes(r.device_space));
  for (const auto& [label, bytes] : memory.at_peak(r.device_space)) r.allocations_at_peak.push_back({label, double(bytes)});
  std::sort(r.allocations_at_peak.begin(), r.allocations_at_peak.end(),
            [](const auto& a, const auto& b) { return a.second != b.second ? a.second > b.second : a.first < b.first; });
  if (r.allocations_at_peak.size() > 10) r.allocations_at_peak.resize(10);
  r.device_bytes_per_grain = r.device_peak_bytes / grains;
  r.host_peak_bytes = host_peak_bytes();
  r.host_bytes_per_grain = r.host_peak_bytes / grains;
  return r;
}

std::string format_bench(const BenchResult& r) {
  std::ostringstream out;
  out << std::setprecision(4);
  out << "scene      " << r.scene_file << " (hash " << r.scene_hash << "): " << r.grains << " grains, " << r.shapes
      << " shapes, " << r.physics << ", dt " << r.dt << " s\n";
  if (!r.from_checkpoint.empty())
    out << "from       " << r.from_checkpoint << " (step " << r.start_step << ", t = " << r.start_time << " s)\n";
  out << "machine    " << r.device << " (" << r.backend << ", " << r.threads << " threads"
      << (r.device != r.host_cpu ? "; host " + r.host_cpu : std::string()) << "), " << r.precision
      << " precision, talus " << r.talus_version << " " << r.commit << ", Kokkos " << r.kokkos_version << "\n";
  out << "timed      " << r.steps << " steps after " << r.warmup << " of warm-up"
      << (r.stopped_early ? " (stopped early)" : "") << ": " << r.wall_seconds << " s, "
      << r.seconds_per_step * 1e3 << " ms per step, " << r.particle_steps_per_second << " particle-steps/s\n";
  out << "lists      " << r.rebuilds_per_step << " pair list rebuilds per step";
  if (r.polyhedra)
    out << ", " << r.feature_listings_per_step << " feature listings per step, " << r.exact_evaluations_per_step
        << " exact feature pair evaluations per step; " << r.listed_feature_pairs_per_grain
        << " feature pairs listed per grain, " << r.feature_pair_slots_per_grain
        << " slots per grain in the two lists (grown " << r.feature_pair_growths << " times)";
  if (r.polyhedra && r.spring_records_per_pair > 0)
    out << "; " << r.spring_records_per_pair << " spring records per candidate pair (grown " << r.spring_growths
        << " times)";
  out << "\n";
  out << "contacts   " << r.touching_pairs_per_grain << " touching partners per grain, " << r.wall_contacts_per_grain
      << " wall contacts per grain, " << r.candidate_pairs_per_grain << " candidate pairs per grain; max overlap "
      << r.max_overlap << " m, kinetic energy " << r.kinetic_energy << " J\n";
  out << "memory     " << mib(r.device_peak_bytes) << " peak of Kokkos allocations in " << r.device_space << " ("
      << kib(r.device_bytes_per_grain) << " per grain";
  if (r.device_total_bytes > 0) out << ", of the device's " << mib(r.device_total_bytes);
  out << "); host peak resident " << mib(r.host_peak_bytes) << " (" << kib(r.host_bytes_per_grain)
      << " per grain)\n";
  if (!r.allocations_at_peak.empty()) {
    out << "largest    allocations held at the peak, per grain:";
    for (const auto& [label, bytes] : r.allocations_at_peak)
      out << " " << label << " " << std::setprecision(4) << bytes / std::max<double>(1, double(r.grains)) << " B;";
    out << "\n";
  }
  if (r.profile_steps > 0) {
    out << "kernels    " << r.profile_steps << " profiled steps, " << r.profiled_seconds_per_step * 1e3
        << " ms per step with a fence around each kernel; per step:\n";
    double listed = 0;
    for (const KernelShare& k : r.kernels) {
      char line[256];
      std::snprintf(line, sizeof line, "  %10.4f ms  %5.1f %%  %7.2f calls  %s%s\n", k.seconds_per_step * 1e3,
                    100 * k.share, k.calls_per_step, k.name.c_str(), k.region ? " (contains kernels)" : "");
      out << line;
      if (!k.region) listed += k.seconds_per_step;
    }
    char line[256];
    std::snprintf(line, sizeof line, "  %10.4f ms  %5.1f %%               host work and launches between kernels\n",
                  (r.profiled_seconds_per_step - listed) * 1e3,
                  r.profiled_seconds_per_step > 0 ? 100 * (1 - listed / r.profiled_seconds_per_step) : 0.0);
    out << line;
  }
  return out.str();
}

std::string bench_json(const BenchResult& r) {
  std::ostringstream out;
  auto field = [&](const std::string& key, const std::string& value, bool last = false) {
    out << "  " << json_string(key) << ": " << value << (last ? "\n" : ",\n");
  };
  auto text = [&](const std::string& key, const std::string& value) { field(key, json_string(value)); };
  auto number = [&](const std::string& key, double value) { field(key, json_number(value)); };
  auto integer = [&](const std::string& key, std::int64_t value) { field(key, std::to_string(value)); };
  out << "{\n";
  text("talus_bench", "1");
  text("scene_file", r.scene_file);
  text("scene_hash", r.scene_hash);
  text("from_checkpoint", r.from_checkpoint);
  integer("start_step", r.start_step);
  number("start_time", r.start_time);
  integer("grains", r.grains);
  integer("shapes", r.shapes);
  text("physics", r.physics);
  number("dt", r.dt);
  text("backend", r.backend);
  text("device", r.device);
  text("host_cpu", r.host_cpu);
  integer("threads", r.threads);
  text("precision", r.precision);
  text("talus_version", r.talus_version);
  text("commit", r.commit);
  text("kokkos_version", r.kokkos_version);
  text("date", r.date);
  integer("warmup_steps", r.warmup);
  integer("timed_steps", r.steps);
  field("stopped_early", r.stopped_early ? "true" : "false");
  number("wall_seconds", r.wall_seconds);
  number("seconds_per_step", r.seconds_per_step);
  number("particle_steps_per_second", r.particle_steps_per_second);
  number("pair_list_rebuilds_per_step", r.rebuilds_per_step);
  number("feature_listings_per_step", r.feature_listings_per_step);
  number("exact_evaluations_per_step", r.exact_evaluations_per_step);
  number("listed_feature_pairs_per_grain", r.listed_feature_pairs_per_grain);
  number("feature_pair_slots_per_grain", r.feature_pair_slots_per_grain);
  integer("feature_pair_growths", r.feature_pair_growths);
  integer("spring_records_per_pair", r.spring_records_per_pair);
  integer("spring_growths", r.spring_growths);
  number("candidate_pairs_per_grain", r.candidate_pairs_per_grain);
  number("touching_partners_per_grain", r.touching_pairs_per_grain);
  number("wall_contacts_per_grain", r.wall_contacts_per_grain);
  number("kinetic_energy", r.kinetic_energy);
  number("max_overlap", r.max_overlap);
  text("device_memory_space", r.device_space);
  number("device_peak_bytes", r.device_peak_bytes);
  number("device_bytes_per_grain", r.device_bytes_per_grain);
  number("device_total_bytes", r.device_total_bytes);
  number("host_peak_bytes", r.host_peak_bytes);
  number("host_bytes_per_grain", r.host_bytes_per_grain);
  out << "  \"device_allocations_at_peak\": [";
  for (std::size_t i = 0; i < r.allocations_at_peak.size(); ++i)
    out << (i ? ", " : "") << "{\"label\": " << json_string(r.allocations_at_peak[i].first)
        << ", \"bytes\": " << json_number(r.allocations_at_peak[i].second) << "}";
  out << "],\n";
  integer("profiled_steps", r.profile_steps);
  number("profiled_seconds_per_step", r.profiled_seconds_per_step);
  out << "  \"kernels\": [";
  for (std::size_t i = 0; i < r.kernels.size(); ++i) {
    const KernelShare& k = r.kernels[i];
    out << (i ? ",\n" : "\n") << "    {\"name\": " << json_string(k.name)
        << ", \"seconds_per_step\": " << json_number(k.seconds_per_step)
        << ", \"calls_per_step\": " << json_number(k.calls_per_step) << ", \"share\": " << json_number(k.share)
        << ", \"region\": " << (k.region ? "true" : "false") << "}";
  }
  out << (r.kernels.empty() ? "]\n" : "\n  ]\n") << "}\n";
  return out.str();
}

}  // namespace talus::io
