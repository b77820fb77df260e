// talus run SCENE.toml [--set k=v ...] [--out DIR] [--threads N] [--resume CHECKPOINT] [--stop-after S] [--force]
#include <Kokkos_Core.hpp>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <csignal>
#include <filesystem>
#include <iostream>

#include "app/commands.hpp"
#include "app/version.hpp"
#include "io/checkpoint.hpp"
#include "io/disk_space.hpp"
#include "io/run_driver.hpp"
#include "io/engine_setup.hpp"
#include "io/scene_parser.hpp"
#include "io/scene_summary.hpp"
#include "io/watchdog.hpp"
#include "kernels/backend_info.hpp"
#include "kernels/config.hpp"

namespace talus::app {

namespace {

// Set by SIGINT/SIGTERM; the run loop polls it between chunks of steps.
std::atomic<bool> stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the stop flag is set from a signal handler");

extern "C" void request_stop(int) { stop_requested.store(true); }

std::string default_out_dir(const RunArguments& args) {
  if (!args.out.empty()) return args.out;
  if (!args.resume.empty()) return std::filesystem::path(args.resume).parent_path().string();
  return "runs/" + std::filesystem::path(args.scene).stem().string();
}

}  // namespace

CLI::App* add_run_command(CLI::App& app, RunArguments& args) {
  auto* cmd = app.add_subcommand("run", "Run a scene: writes DIR/run.h5, DIR/run.xdmf, DIR/scene.resolved.toml and "
                                        "DIR/checkpoint.bin");
  cmd->add_option("scene", args.scene, "Scene file (TOML)")->required();
  cmd->add_option("--set", args.overrides, "Override a scene key: path.key=value (repeatable)");
  cmd->add_option("--out", args.out,
                  "Output directory (default runs/<scene name>; with --resume, the checkpoint's directory)");
  add_threads_option(*cmd, args.threads);
  cmd->add_option("--resume", args.resume,
                  "Continue a run from its checkpoint.bin (in its own directory unless --out names another)");
  cmd->add_option("--stop-after", args.stop_after,
                  "Wall-clock seconds after which the run writes a checkpoint, closes run.h5 marked incomplete "
                  "and exits with 75 (resume it with --resume)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--stop-at", args.stop_at,
                  "Simulated time (s, rounded to whole steps) at which the run stops as with --stop-after")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--force", args.force, "Replace the run files of an existing output directory");
  return cmd;
}

int run_command(const RunArguments& args) {
  io::Scene scene;
  io::BuiltScene built;
  io::Checkpoint checkpoint;
  const std::string out_dir = default_out_dir(args);
  // Resuming continues the run in its own directory (its run.h5 goes on)
  // unless --out names another one (a new run.h5 from the checkpoint on).
  bool in_place = false;
  if (!args.resume.empty()) {
    std::error_code ec;
    const std::filesystem::path own = std::filesystem::path(args.resume).parent_path();
    in_place = args.out.empty() || std::filesystem::equivalent(own.empty() ? "." : own, out_dir, ec);
  }
  const bool force = args.force || in_place;
  try {
    scene = io::parse_scene_file(args.scene, args.overrides);
    if (!args.resume.empty()) checkpoint = io::read_checkpoint(args.resume);
    io::check_output_directory(out_dir, force);
    built = io::prepare_scene(scene);
  } catch (const io::SceneError& error) {
    std::cerr << "talus run: the scene is not valid (nothing was written):\n" << error.what() << "\n";
    return kExitBadScene;
  } catch (const io::CheckpointError& error) {
    std::cerr << "talus run: " << error.what() << "\n";
    return kExitBadScene;
  } catch (const std::runtime_error& error) {
    std::cerr << "talus run: " << error.what() << "\n";
    return kExitOutputExists;
  }

  const std::string backend = default_execution_space();
  const std::int64_t threads = ExecSpace().concurrency();
  io::SceneSummary summary = io::summarize(scene, built);
  const std::int64_t resumed_at = checkpoint.has("step") ? checkpoint.integer("step") : 0;
  const std::string cost = predict_summary_cost(summary, std::max<std::int64_t>(0, summary.steps - resumed_at),
                                                scene.simulation.end == io::EndCondition::Rest);
  std::cout << io::format_summary(summary, backend, threads) << cost << study_summary(scene)
            << "output     " << out_dir
            << (args.resume.empty() ? "" : " (resuming from " + args.resume + ")") << "\n"
            << std::flush;

  // The run's buffers are this machine's memory on a host backend, the
  // device's on a GPU: a run that cannot fit is refused before anything is
  // allocated or written.
  {
    const double needed = io::estimated_device_bytes(scene, built);
    const bool host = runs_on_host();
    const double available = host ? io::available_host_bytes() : device_memory().free;
    if (available > 0 && needed > available) {
      std::cerr << "talus run: the run needs about " << needed / 1073741824.0 << " GiB of "
                << (host ? "memory" : "device memory") << " (" << built.grains.size()
                << " grains: state, candidate and feature pair buffers with simulation.pairs_per_grain = "
                << scene.simulation.pairs_per_grain.value_or(0)
                << " and simulation.feature_pairs_per_grain = " << scene.simulation.feature_pairs_per_grain
                << "), more than the " << available / 1073741824.0 << " GiB "
                << (host ? "this machine has available" : "free on " + device_name())
                << " (nothing was written): a smaller or coarser scene, lower capacities with --set, or a "
                << (host ? "machine" : "device") << " with more memory\n";
      return kExitBadScene;
    }
  }

  io::RunOptions options;
  options.out_dir = out_dir;
  options.force = force;
  options.talus_version = TALUS_VERSION;
  options.backend = backend;
  options.threads = threads;
  options.terminal = isatty(STDERR_FILENO) != 0;
  options.stop = &stop_requested;
  options.resume = args.resume.empty() ? nullptr : &checkpoint;
  options.resume_path = args.resume;
  options.overrides = args.overrides;
  options.resume_in_place = in_place;
  options.stop_after_seconds = args.stop_after;
  options.stop_at_time = args.stop_at;
  options.engine_ready = [] {
    std::signal(SIGINT, request_stop);
    std::signal(SIGTERM, request_stop);
  };
  try {
    const io::RunOutcome outcome = io::run_scene(scene, built, options);
    std::cout << "wrote      " << out_dir << "/run.h5 (" << outcome.frames << " frames"
              << (outcome.complete ? "" : ", marked incomplete") << "), " << out_dir << "/run.xdmf, "
              << outcome.checkpoint_path << "\n";
    if (outcome.interrupted) {
      std::cout << "resume     " << io::resume_command(args.scene, outcome.checkpoint_path, args.overrides) << "\n";
      return outcome.stopped_on_time ? kExitStoppedOnTime : kExitInterrupted;
    }
    return kExitOk;
  } catch (const io::RunUnstable& error) {
    std::cerr << "talus run: " << error.what() << "\n";
    const std::string checkpoint = out_dir + "/checkpoint.bin";
    std::error_code ec;
    if (std::filesystem::exists(checkpoint, ec)) {
      const io::Checkpoint last = io::read_checkpoint(checkpoint);
      std::cerr << "  " << out_dir << "/run.h5 is marked failed; " << checkpoint << " holds the last good state (step "
                << last.integer("step") << ", t = " << last.real("time") << " s), which the unstable one did not "
                << "overwrite\n";
    } else if (std::filesystem::exists(out_dir + "/run.h5", ec)) {
      std::cerr << "  " << out_dir << "/run.h5 is marked failed; no checkpoint was written before (set "
                << "output.checkpoint_interval to keep one)\n";
    } else {
      std::cerr << "  nothing was run: " << out_dir << " holds the resolved scene only\n";
    }
    return kExitUnstable;
  } catch (const io::CheckpointError& error) {
    // A checkpoint that cannot continue this run: refused before anything is written.
    std::cerr << "talus run: " << error.what() << "\n";
    return kExitBadScene;
  } catch (const std::exception& error) {
    std::cerr << "talus run: the run failed: " << error.what() << "\n";
    const std::string what = error.what();
    const std::string full = io::full_disk_note(out_dir);
    if (!full.empty())
      std::cerr << "  (" << full << ": free some space, or give --out a directory on another disk; "
                << out_dir << "/run.h5.part holds what was written, marked incomplete if it could be closed)\n";
    if (what.find("capacity") != std::string::npos || what.find("buffer") != std::string::npos)
      std::cerr << "  (the scene's capacities: simulation.pairs_per_grain = "
                << scene.simulation.pairs_per_grain.value_or(0)
                << ", simulation.feature_pairs_per_grain = " << scene.simulation.feature_pairs_per_grain
                << " per grain; raise them with --set)\n";
    return kExitFailure;
  }
}

}  // namespace talus::app
