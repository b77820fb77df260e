#pragma once
// One run from a built scene to DIR/run.h5 + DIR/run.xdmf (+ checkpoints):
// drives the time loop in whole steps between output events (frames, series
// samples, checkpoints), checks the end condition, reports progress, and on
// a stop request (Ctrl-C, SIGTERM) ends with a checkpoint and a closed
// run.h5 marked complete = 0.
//
// Checkpoints and resume (io/README.md, "Checkpoints"): every checkpoint
// is written right after a forced rebuild of the engine's lists, and holds
// the engine's whole carried state (grain state, contact history by key,
// dissipation totals). A resume builds the engine, imports that state (the
// same rebuild, then the history by key) and goes on from the checkpoint's
// step: nothing is simulated again, and the run continues bit for bit as
// the run that wrote the checkpoint would have.
#include <atomic>
#include <functional>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "io/checkpoint.hpp"
#include "io/scene.hpp"
#include "io/scene_builder.hpp"

namespace talus::io {

struct RunOptions {
  // Created (with scene.resolved.toml) once the engine is set up, so a scene
  // the engine refuses leaves nothing behind. An existing directory is an
  // error unless `force`; with `force` only talus' own files in it are replaced.
  std::string out_dir;
  bool force = false;
  std::string talus_version;
  std::string backend;
  std::int64_t threads = 0;
  bool terminal = false;                        // progress as one rewritten line
  const std::atomic<bool>* stop = nullptr;      // set asynchronously to end the run early
  // Called once the engine is built (and a resume imported), before anything
  // is written: until then a stop has nothing to save (talus run installs
  // its Ctrl-C handler here, so that Ctrl-C ends the set-up at once).
  std::function<void()> engine_ready;
  const Checkpoint* resume = nullptr;
  std::string resume_path;                      // the checkpoint's file (messages)
  std::vector<std::string> overrides;           // the run's --set, for the resume command it states
  bool resume_in_place = false;                 // continue out_dir/run.h5 (the checkpoint's own run)
  double stop_after_seconds = 0.0;              // > 0: stop with a checkpoint after this much wall time
  double stop_at_time = -1.0;                   // >= 0: stop with a checkpoint at this simulated time (whole steps)
  std::ostream* progress = nullptr;             // where progress goes (stderr by default)
  double plain_progress_interval = 10.0;        // s of wall time between plain progress lines
};

struct RunOutcome {
  bool complete = false;  // reached its end condition
  bool interrupted = false;       // stopped by a signal or --stop-after, with a checkpoint
  bool stopped_on_time = false;   // --stop-after or --stop-at reached
  std::int64_t resumed_at_step = -1;  // the checkpoint's step, -1 for a fresh run
  bool at_rest = false;   // end = rest and rest was reached
  std::string end_reason;
  std::int64_t steps = 0;
  double time = 0.0;
  double wall_seconds = 0.0;
  std::int64_t frames = 0;
  std::string checkpoint_path;  // the last checkpoint written ("" if none)
};

// Throws CheckpointError naming the checkpoint file and what differs when
// the checkpoint cannot continue this run bit for bit (another scene, dt,
// physics variant, backend, thread count or talus version).
void check_resumable(const Checkpoint& checkpoint, const std::string& path, const std::string& scene_toml, double dt,
                     const std::string& physics, const RunOptions& options);

RunOutcome run_scene(const Scene& scene, const BuiltScene& built, const RunOptions& options);

// The command that resumes a run from `checkpoint`: the scene file, the
// checkpoint and the run's --set overrides, each quoted for a POSIX shell.
std::string resume_command(const std::string& scene_file, const std::string& checkpoint,
                           const std::vector<std::string>& overrides);

// The files a run writes into its directory.
const std::vector<std::string>& run_output_files();
// The files talus analyze writes beside them (app/cmd_analyze.cpp,
// app/plots/plot_runout.py). A run that replaces another (--force) removes
// them with the run's files: they describe the run it replaces.
const std::vector<std::string>& analysis_output_files();
// Throws std::runtime_error if `dir` exists and `force` is false.
void check_output_directory(const std::string& dir, bool force);

}  // namespace talus::io
