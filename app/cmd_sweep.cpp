// talus sweep run SWEEP --out DIR [--jobs N] [--threads T] [--retry-failed]
// talus sweep status DIR
// talus sweep task DIR (ID | --index K) [--stop-after S] [--threads T]
// talus sweep slurm SWEEP --out DIR [--partition P] [--time T] [--gpus-per-task G] ...
// A sweep file (io/sweep.hpp) is planned into a sweep directory once: every
// run's scene parsed with its overrides and built, so that a wrong override
// is refused before anything runs, and its grains, steps and predicted cost
// written to the manifest. `run` then works through it locally; `slurm`
// writes the job array that does the same on a cluster; both run each run
// through `task`.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "app/child_process.hpp"
#include "app/commands.hpp"
#include "io/engine_setup.hpp"
#include "io/atomic_file.hpp"
#include "io/progress.hpp"
#include "io/scene_parser.hpp"
#include "io/scene_summary.hpp"
#include "io/slurm_script.hpp"
#include "io/sweep.hpp"

namespace talus::app {

namespace {

namespace fs = std::filesystem;

// Every run of the sweep parsed and built (nothing written until all are
// valid); then the resolved scenes, the manifest and the sweep file's copy.
std::vector<io::ManifestEntry> plan_sweep(const io::SweepFile& sweep, const std::string& dir) {
  const std::vector<io::SweepRun> runs = io::expand_sweep(sweep);
  std::vector<io::ManifestEntry> entries;
  std::vector<std::string> scenes;
  const bool terminal = isatty(STDERR_FILENO) != 0;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const io::SweepRun& run = runs[k];
    std::cerr << (terminal ? "\r" : "") << "planning   run " << k + 1 << " of " << runs.size() << ": " << run.id
              << (terminal ? "\033[K" : "\n") << std::flush;
    io::Scene scene;
    io::BuiltScene built;
    try {
      scene = io::parse_scene_file(run.scene_path, run.overrides);
      built = io::prepare_scene(scene);
    } catch (const io::SceneError& error) {
      if (terminal) std::cerr << "\n";
      std::string overrides;
      for (const auto& o : run.overrides) overrides += " --set " + o;
      throw io::SweepError(run.where + ": run " + run.id + " is not a valid scene (" + run.scene_path + overrides +
                           "):\n" + error.what());
    }
    io::SceneSummary summary = io::summarize(scene, built);
    predict_summary_cost(summary, summary.steps, scene.simulation.end == io::EndCondition::Rest);
    io::ManifestEntry e;
    e.id = run.id;
    e.series = run.series;
    e.grains = summary.grains;
    e.steps = summary.steps;
    e.predicted_seconds =
        summary.cost_known ? std::round(5.0 * (summary.cost_low_seconds + summary.cost_high_seconds)) / 10.0 : -1.0;
    e.scene_hash = io::scene_hash(scene);
    e.overrides = run.overrides;
    entries.push_back(std::move(e));
    scenes.push_back("# " + run.id + ": " + run.scene_path + " as sweep " + sweep.path + " sets it\n" +
                     io::resolved_scene_toml(scene));
  }
  if (terminal) std::cerr << "\n";
  fs::create_directories(fs::path(dir) / "scenes");
  fs::create_directories(fs::path(dir) / "runs");
  fs::create_directories(fs::path(dir) / "logs");
  fs::create_directories(fs::path(dir) / "state");
  for (std::size_t k = 0; k < runs.size(); ++k) io::write_text_atomically(io::run_scene_path(dir, runs[k].id), scenes[k]);
  io::write_manifest(dir, entries);
  // Last: a directory with this copy has a whole plan.
  io::write_text_atomically(io::sweep_copy_path(dir), sweep.text);
  return entries;
}

// The sweep's directory, planned if it is new; refused if another sweep's.
std::vector<io::ManifestEntry> sweep_directory(const std::string& sweep_file, const std::string& dir) {
  const io::SweepFile sweep = io::read_sweep_file(sweep_file);
  if (io::check_sweep_directory(dir, sweep)) return io::refresh_manifest(dir);
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec))
    throw io::SweepError(dir + " exists and is no sweep directory (it has no sweep.toml); give --out a new directory");
  return plan_sweep(sweep, dir);
}

std::string predicted(double seconds) { return seconds < 0 ? "unknown" : io::format_duration(seconds); }

int sweep_status(const std::string& dir) {
  const std::vector<io::ManifestEntry> entries = io::refresh_manifest(dir);
  std::size_t width = 2;
  for (const auto& e : entries) width = std::max(width, e.id.size());
  std::cout << std::left << std::setw(static_cast<int>(width)) << "id" << "  " << std::setw(8) << "state"
            << std::right << std::setw(9) << "grains" << std::setw(11) << "steps" << std::setw(12) << "predicted"
            << "  reason\n";
  double pending_seconds = 0;
  bool pending_known = true;
  for (const auto& e : entries) {
    std::cout << std::left << std::setw(static_cast<int>(width)) << e.id << "  " << std::setw(8)
              << io::state_name(e.state) << std::right << std::setw(9) << e.grains << std::setw(11) << e.steps
              << std::setw(12) << predicted(e.predicted_seconds) << "  " << e.reason << "\n";
    if (e.state != io::RunState::Done) {
      pending_known = pending_known && e.predicted_seconds >= 0;
      pending_seconds += std::max(0.0, e.predicted_seconds);
    }
  }
  std::cout << io::state_counts(entries);
  if (pending_seconds > 0)
    std::cout << "; what is not done is predicted to take " << (pending_known ? "" : "at least ")
              << io::format_duration(pending_seconds) << " on this device, one run at a time";
  std::cout << "\n";
  // The manifest follows the state files (a read-only directory is only read).
  if (::access(dir.c_str(), W_OK) == 0) io::write_manifest(dir, entries);
  return kExitOk;
}

std::string task_id(const SweepArguments& args) {
  if (args.index < 0) return args.id;
  const std::vector<io::ManifestEntry> entries = io::read_manifest(args.dir);
  if (static_cast<std::size_t>(args.index) >= entries.size())
    throw io::SweepError(io::manifest_path(args.dir) + ": --index " + std::to_string(args.index) +
                         " is past its last run (" + std::to_string(entries.size()) + " runs, indices 0 to " +
                         std::to_string(entries.size() - 1) + ")");
  return entries[static_cast<std::size_t>(args.index)].id;
}

}  // namespace

CLI::App* add_sweep_command(CLI::App& app, SweepArguments& args) {
  auto* cmd = app.add_subcommand("sweep", "Run a sweep file's grid of scenes, here or on a Slurm cluster");
  cmd->require_subcommand(1);

  auto* run = cmd->add_subcommand("run", "Run a sweep here, --jobs runs at a time; run it again to go on after a stop");
  run->add_option("sweep", args.sweep, "Sweep file (TOML; configs/sweeps/)")->required();
  run->add_option("--out", args.dir, "Sweep directory (made on the first call)")->required();
  run->add_option("--jobs", args.jobs, "Runs at a time")->check(CLI::Range(1, 4096));
  run->add_option("--threads", args.threads, "Threads per run on a host backend (default: the cores over --jobs)")
      ->check(CLI::Range(1, 65536));
  run->add_flag("--retry-failed", args.retry_failed, "Run again the runs that failed before");
  run->callback([&args] { args.action = "run"; });

  auto* status = cmd->add_subcommand("status", "Print a sweep directory's runs and their states");
  status->add_option("dir", args.dir, "Sweep directory")->required();
  status->callback([&args] { args.action = "status"; });

  auto* task = cmd->add_subcommand("task", "Run one run of a sweep directory (what sweep run and the Slurm array "
                                           "call): 0 done, 75 stopped on time (call again to resume), 1 failed");
  task->add_option("dir", args.dir, "Sweep directory")->required();
  task->add_option("id", args.id, "The run's id (or --index)");
  task->add_option("--index", args.index, "The run's line in the manifest, from 0")->check(CLI::NonNegativeNumber);
  task->add_option("--stop-after", args.stop_after, "Wall-clock seconds after which the run stops with a checkpoint")
      ->check(CLI::PositiveNumber);
  task->add_option("--threads", args.threads, "Threads on a host backend")->check(CLI::Range(1, 65536));
  task->callback([&args] { args.action = "task"; });

  auto* slurm = cmd->add_subcommand("slurm", "Plan a sweep and write its Slurm job array (one run a task, in pieces "
                                             "that requeue themselves) and the report job after it");
  slurm->add_option("sweep", args.sweep, "Sweep file (TOML; configs/sweeps/)")->required();
  slurm->add_option("--out", args.dir, "Sweep directory (on a file system the cluster's nodes share)")->required();
  slurm->add_option("--partition", args.partition, "Partition (default: the cluster's default)");
  slurm->add_option("--account", args.account, "Account to charge");
  slurm->add_option("--time", args.time, "Time limit of each piece, as sbatch takes it (default 24:00:00)");
  slurm->add_option("--gpus-per-task", args.gpus_per_task, "GPUs per run (0: a CPU partition)")
      ->check(CLI::Range(0, 64));
  slurm->add_option("--cpus-per-task", args.cpus_per_task, "CPU cores per run (its OpenMP threads on a CPU build)")
      ->check(CLI::Range(1, 65536));
  slurm->add_option("--margin", args.margin,
                    "Seconds of each piece's time limit kept for its checkpoint and requeue (default 300)")
      ->check(CLI::PositiveNumber);
  slurm->callback([&args] { args.action = "slurm"; });
  return cmd;
}

bool sweep_needs_kokkos(const SweepArguments& args) { return args.action == "run" || args.action == "slurm"; }

int sweep_command(const SweepArguments& args) {
  try {
    if (args.action == "status") return sweep_status(args.dir);
    if (args.action == "task") {
      if (args.id.empty() == (args.index < 0)) {
        std::cerr << "talus sweep task: give the run's id or --index, one of them\n";
        return kExitUsage;
      }
      return run_sweep_task(args.dir, task_id(args), args.stop_after, args.threads);
    }
    const std::vector<io::ManifestEntry> entries = sweep_directory(args.sweep, args.dir);
    std::cerr << "sweep      " << args.dir << ": " << io::state_counts(entries) << "\n";
    if (args.action == "run") return run_sweep_locally(args.dir, args.jobs, args.threads, args.retry_failed);
    io::SlurmOptions options;
    options.talus = own_executable();
    options.partition = args.partition;
    options.account = args.account;
    options.time = args.time;
    options.gpus_per_task = args.gpus_per_task;
    options.cpus_per_task = args.cpus_per_task;
    options.margin_seconds = args.margin;
    std::cout << io::write_slurm_scripts(args.dir, entries.size(), options);
    return kExitOk;
  } catch (const io::SweepError& error) {
    std::cerr << "talus sweep: " << error.what() << "\n";
    return kExitBadScene;
  } catch (const std::invalid_argument& error) {
    std::cerr << "talus sweep slurm: " << error.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& error) {
    std::cerr << "talus sweep: " << error.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace talus::app
