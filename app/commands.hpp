#pragma once
// The talus subcommands: each registers its options on the CLI11 app and
// runs after Kokkos is up. The work itself lives in io/ (scenes, output) and
// core/ (the time loop); these files only parse and wire.
#include <CLI/CLI.hpp>

#include "io/scene_summary.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace talus::app {

// Exit codes shared by the subcommands.
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,      // the run failed (engine error, I/O error)
  kExitBadScene = 2,     // the scene or an override is wrong: nothing was written
  kExitOutputExists = 3, // the output directory exists and --force was not given
  kExitUnstable = 4,     // the watchdog stopped the run (io/watchdog.hpp): run.h5 marked failed, last good checkpoint kept
  kExitUsage = 64,       // the command line names no talus command (sysexits' EX_USAGE)
  kExitStoppedOnTime = 75, // --stop-after or --stop-at reached: checkpoint written, run.h5 marked incomplete; resume it
  kExitInterrupted = 130 // Ctrl-C or SIGTERM: checkpoint written, run.h5 marked incomplete
};

struct RunArguments {
  std::string scene;
  std::vector<std::string> overrides;
  std::string out;
  int threads = 0;
  std::string resume;
  double stop_after = 0;  // s of wall time; 0: no limit
  double stop_at = -1;    // s of simulated time; < 0: none
  bool force = false;
};
CLI::App* add_run_command(CLI::App& app, RunArguments& args);
int run_command(const RunArguments& args);

struct BenchArguments {
  std::string scene;
  std::vector<std::string> overrides;
  std::string from;         // checkpoint to start from
  long warmup = 100;
  long steps = 1000;
  long profile_steps = 200;
  std::string json;         // file, or "-" for standard output
  bool record_cost = false; // append the rate to the cost model (io/cost_model.hpp)
  int threads = 0;
};
CLI::App* add_bench_command(CLI::App& app, BenchArguments& args);
int bench_command(const BenchArguments& args);

// --threads N (validated: a whole number from 1 to 65536).
void add_threads_option(CLI::App& command, int& threads);

// Fills the summary's predicted wall time of `steps` steps on this device
// (from the cost model) and returns its "cost" line.
std::string predict_summary_cost(io::SceneSummary& summary, std::int64_t steps, bool at_most);
// The next cheaper and dearer settings the accuracy-cost study measured, for
// a column scene it covered ("" otherwise).
std::string study_summary(const io::Scene& scene);

struct InspectArguments {
  std::string scene;
  std::vector<std::string> overrides;
  bool json = false;
  bool listing = false;
};
CLI::App* add_inspect_command(CLI::App& app, InspectArguments& args);
int inspect_command(const InspectArguments& args);

struct AnalyzeArguments {
  std::vector<std::string> runs;       // output directories of `talus run` (or their run.h5): one run's pieces, in order
  double link_factor = 1.2;            // deposit clusters: link when closer than this times r_a + r_b
  std::optional<double> alpha_c_inf;   // for the finite-size scaling axis
  bool no_plots = false;
};
CLI::App* add_analyze_command(CLI::App& app, AnalyzeArguments& args);
int analyze_command(const AnalyzeArguments& args);

struct SweepArguments {
  std::string action;  // run, status, task, slurm: the subcommand given
  std::string sweep;   // the sweep file
  std::string dir;     // the sweep directory
  int jobs = 1;
  int threads = 0;     // per run; 0: this machine's cores shared by the jobs
  bool retry_failed = false;
  std::string id;      // sweep task: the run's id, or
  long index = -1;     // its line in the manifest, from 0 (a Slurm array index)
  double stop_after = 0;
  // sweep slurm
  std::string partition, time = "24:00:00", account;
  int gpus_per_task = 0, cpus_per_task = 1;
  double margin = 300;  // s of the time limit left for the checkpoint and the requeue
};
CLI::App* add_sweep_command(CLI::App& app, SweepArguments& args);
// Whether the subcommand needs Kokkos (planning predicts costs on this device).
bool sweep_needs_kokkos(const SweepArguments& args);
int sweep_command(const SweepArguments& args);

// One run of a sweep directory, in child processes (talus run, talus
// analyze): its state file says how it ended. Returns 0 (done), 75 (stopped
// on time: run it again to resume), 130 (interrupted), 1 (failed).
int run_sweep_task(const std::string& dir, const std::string& id, double stop_after, int threads);
// The sweep directory's runs that are not done, `jobs` tasks at a time,
// with one progress line for the whole sweep.
int run_sweep_locally(const std::string& dir, int jobs, int threads, bool retry_failed);

struct ReportArguments {
  std::vector<std::string> inputs;  // a sweep directory, or run directories
  std::string out;
  std::optional<double> alpha_c_inf;
  std::string heights;
  bool no_figures = false;
};
CLI::App* add_report_command(CLI::App& app, ReportArguments& args);
int report_command(const ReportArguments& args);  // host only: no Kokkos

CLI::App* add_scene_reference_command(CLI::App& app);
int scene_reference_command();

}  // namespace talus::app
