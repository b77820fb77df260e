// talus bench SCENE.toml [--set k=v ...] [--from CHECKPOINT] [--warmup N] [--steps N] [--profile-steps N]
//                        [--json FILE] [--record-cost] [--threads N]
#include <Kokkos_Core.hpp>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "app/commands.hpp"
#include "app/commit.hpp"
#include "app/version.hpp"
#include "io/bench.hpp"
#include "io/cost_model.hpp"
#include "io/engine_setup.hpp"
#include "io/atomic_file.hpp"
#include "io/scene_parser.hpp"

namespace talus::app {

namespace {

std::atomic<bool> bench_stop{false};
extern "C" void request_bench_stop(int) { bench_stop.store(true); }

}  // namespace

CLI::App* add_bench_command(CLI::App& app, BenchArguments& args) {
  auto* cmd = app.add_subcommand(
      "bench", "Time whole steps of a scene (after a warm-up, optionally from a checkpoint): particle-steps/s, "
               "contacts, list rebuilds and feature listings per step, time per kernel, peak memory per grain");
  cmd->add_option("scene", args.scene, "Scene file (TOML)")->required();
  cmd->add_option("--set", args.overrides, "Override a scene key: path.key=value (repeatable)");
  cmd->add_option("--from", args.from,
                  "Start from this checkpoint.bin of a run of the same scene (a collapse timed mid-flow)");
  cmd->add_option("--warmup", args.warmup, "Untimed steps first")->check(CLI::NonNegativeNumber);
  cmd->add_option("--steps", args.steps, "Timed steps")->check(CLI::PositiveNumber);
  cmd->add_option("--profile-steps", args.profile_steps,
                  "Steps after the timed ones with a fence around each kernel, for the time per kernel (0: none)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--json", args.json, "Also write the result as JSON to FILE ('-': standard output, the text then "
                                       "goes to standard error)");
  cmd->add_flag("--record-cost", args.record_cost,
                "Append the measured rate to the cost model that talus inspect and talus run predict wall time "
                "from ($TALUS_COST_MODEL, else bench/cost_model.toml of the source tree)");
  add_threads_option(*cmd, args.threads);
  return cmd;
}

int bench_command(const BenchArguments& args) {
  io::Scene scene;
  io::BuiltScene built;
  io::Checkpoint checkpoint;
  try {
    scene = io::parse_scene_file(args.scene, args.overrides);
    if (!args.from.empty()) checkpoint = io::read_checkpoint(args.from);
    built = io::prepare_scene(scene);
  } catch (const io::SceneError& error) {
    std::cerr << "talus bench: the scene is not valid:\n" << error.what() << "\n";
    return kExitBadScene;
  } catch (const io::CheckpointError& error) {
    std::cerr << "talus bench: " << error.what() << "\n";
    return kExitBadScene;
  }

  io::BenchOptions options;
  options.warmup = args.warmup;
  options.steps = args.steps;
  options.profile_steps = args.profile_steps;
  options.from = args.from.empty() ? nullptr : &checkpoint;
  options.from_path = args.from;
  options.scene_file = args.scene;
  options.talus_version = TALUS_VERSION;
  options.commit = TALUS_COMMIT;
  options.progress = &std::cerr;
  options.terminal = isatty(STDERR_FILENO) != 0;
  options.stop = [] { return bench_stop.load(); };
  std::signal(SIGINT, request_bench_stop);
  std::signal(SIGTERM, request_bench_stop);
  io::BenchResult result;
  try {
    result = io::run_bench(scene, built, options);
  } catch (const io::CheckpointError& error) {
    std::cerr << "talus bench: " << error.what() << "\n";
    return kExitBadScene;
  } catch (const std::exception& error) {
    std::cerr << "talus bench: the scene could not be stepped: " << error.what() << "\n";
    return kExitFailure;
  }
  const bool json_to_stdout = args.json == "-";
  (json_to_stdout ? std::cerr : std::cout) << io::format_bench(result) << std::flush;
  if (json_to_stdout) {
    std::cout << io::bench_json(result) << std::flush;
  } else if (!args.json.empty()) {
    try {
      io::write_text_atomically(args.json, io::bench_json(result));
    } catch (const std::exception& error) {
      std::cerr << "talus bench: cannot write " << args.json << ": " << error.what() << "\n";
      return kExitFailure;
    }
    std::cout << "wrote      " << args.json << "\n";
  }
  if (args.record_cost && !result.stopped_early) {
    io::CostMeasurement m;
    m.device = result.device;
    m.backend = result.backend;
    m.threads = result.threads;
    m.family = result.polyhedra ? "polyhedra" : "spheres";
    m.grains = result.grains;
    m.particle_steps_per_second = result.particle_steps_per_second;
    m.mid_flow = !result.from_checkpoint.empty();
    m.scene = result.scene_file;
    m.scene_hash = result.scene_hash;
    m.commit = result.commit;
    m.date = result.date;
    const std::string path = io::cost_model_path(TALUS_SOURCE_DIR);
    try {
      io::append_cost_measurement(path, m);
    } catch (const std::exception& error) {
      std::cerr << "talus bench: " << error.what() << " (set TALUS_COST_MODEL to a file you can write)\n";
      return kExitFailure;
    }
    std::cout << "recorded   " << m.particle_steps_per_second << " particle-steps/s of " << m.family << " in "
              << path << "\n";
  }
  return result.stopped_early ? kExitInterrupted : kExitOk;
}

}  // namespace talus::app
