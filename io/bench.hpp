#pragma once
// talus bench: whole steps of a scene timed as `talus run` would step them
// (the same built scene, step variant and time step), from its start or from
// a checkpoint (so that a collapse is timed mid-flow).
//
// Three windows, in order:
//   warm-up    untimed steps (first list builds, caches, the GPU's clocks);
//   timed      `steps` steps with nothing but an allocation tracker attached:
//              particle-steps/s, list rebuilds and feature listings per step;
//   profiled   `profile_steps` more steps with the kernel timer attached
//              (core/kernel_timer.hpp: Kokkos fences around each kernel), for
//              the time per kernel; the timed window's throughput is not
//              disturbed by those fences.
// Peak memory: the Kokkos allocations of the engine's memory space from the
// engine's construction on (core/allocation_tracker.hpp), and the process'
// peak resident set on the host.
#include <cstdint>
#include <functional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "io/checkpoint.hpp"
#include "io/scene.hpp"
#include "io/scene_builder.hpp"

namespace talus::io {

struct BenchOptions {
  std::int64_t warmup = 100;
  std::int64_t steps = 1000;
  std::int64_t profile_steps = 200;  // 0: no per-kernel profile
  const Checkpoint* from = nullptr;  // start from this state (same scene and dt)
  std::string from_path;             // its file (messages, the result)
  std::string scene_file;
  std::string talus_version;
  std::string commit;
  std::ostream* progress = nullptr;  // progress with an ETA (none if null)
  bool terminal = false;
  std::function<bool()> stop;  // polled between chunks of steps: true ends the bench early
};

// One row of the per-kernel profile, per step of the profiled window.
struct KernelShare {
  std::string name;
  double seconds_per_step = 0;
  double calls_per_step = 0;
  double share = 0;  // of the profiled window's time per step
  bool region = false;
};

struct BenchResult {
  // What ran, and where.
  std::string scene_file, scene_hash, physics, from_checkpoint;
  std::int64_t grains = 0, shapes = 0;
  bool polyhedra = false;
  double dt = 0;
  std::int64_t start_step = 0;  // the checkpoint's step, or 0
  double start_time = 0;
  std::string backend, device, host_cpu, precision, talus_version, commit, kokkos_version, date;
  std::int64_t threads = 0;
  // The timed window.
  std::int64_t warmup = 0, steps = 0;
  bool stopped_early = false;  // stop() ended the bench in its timed window
  double wall_seconds = 0, seconds_per_step = 0, particle_steps_per_second = 0;
  double rebuilds_per_step = 0, feature_listings_per_step = 0, exact_evaluations_per_step = 0;
  // The feature pair listing when the timing ended: entries listed, and the
  // slots the two alternating lists hold (they grow as listings need).
  double listed_feature_pairs_per_grain = 0, feature_pair_slots_per_grain = 0;
  std::int64_t feature_pair_growths = 0;
  std::int64_t spring_records_per_pair = 0;  // with friction: records of a grain pair's springs (feature_pair_history.hpp)
  std::int64_t spring_growths = 0;
  // At the end of the timed window.
  double candidate_pairs_per_grain = 0;   // pair list rows (each pair once) per grain
  double touching_pairs_per_grain = 0;    // 2 x touching grain pairs / grains: partners per grain
  double wall_contacts_per_grain = 0;
  double kinetic_energy = 0, max_overlap = 0;
  // The profiled window.
  std::int64_t profile_steps = 0;
  double profiled_seconds_per_step = 0;   // with the fences of the profile
  std::vector<KernelShare> kernels;       // kernels and copies, longest first; regions after
  // Memory.
  std::string device_space;               // the engine's memory space ("Host" on a host backend)
  double device_peak_bytes = 0, device_bytes_per_grain = 0;
  double host_peak_bytes = 0, host_bytes_per_grain = 0;
  double device_total_bytes = 0;          // the device's memory (0 on a host backend)
  // The largest allocations held at the device peak: label, bytes (at most 10).
  std::vector<std::pair<std::string, double>> allocations_at_peak;
};

// Builds the engine for `built` (as talus run would), imports `options.from`
// if given, and runs the three windows. Throws CheckpointError when the
// checkpoint belongs to another scene or time step, std::invalid_argument
// when the engine refuses the scene.
BenchResult run_bench(const Scene& scene, const BuiltScene& built, const BenchOptions& options);

// As text for a person, and as one JSON object (every field of BenchResult).
std::string format_bench(const BenchResult& result);
std::string bench_json(const BenchResult& result);

}  // namespace talus::io
