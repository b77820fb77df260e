#pragma once
// One run from a built scene to DIR/run.h5 + DIR/run.xdmf (+ checkpoints):
// drives the time loop in whole steps between output events (frames, series
// samples, checkpoints), checks the end condition, reports progress, and on
// a stop request (Ctrl-C, SIGTERM) ends with a checkpoint and a closed
// run.h5 marked complete = 0.
//
// Resume: the engine does not export its internal state (contact history,
// body-frame spins, pair list) yet, so a resumed run replays the run
// deterministically from step 0 to the checkpoint's step and checks that
// the state there equals the checkpoint's bit for bit (same backend and
// thread count), then goes on. The result equals the uninterrupted run.
#include <atomic>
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
  const Checkpoint* resume = nullptr;
  std::ostream* progress = nullptr;             // where progress goes (stderr by default)
  double plain_progress_interval = 10.0;        // s of wall time between plain progress lines
};

struct RunOutcome {
  bool complete = false;  // reached its end condition
  bool interrupted = false;
  bool at_rest = false;   // end = rest and rest was reached
  std::string end_reason;
  std::int64_t steps = 0;
  double time = 0.0;
  double wall_seconds = 0.0;
  std::int64_t frames = 0;
  std::string checkpoint_path;  // the last checkpoint written ("" if none)
};

RunOutcome run_scene(const Scene& scene, const BuiltScene& built, const RunOptions& options);

// The files a run writes into its directory.
const std::vector<std::string>& run_output_files();
// Throws std::runtime_error if `dir` exists and `force` is false.
void check_output_directory(const std::string& dir, bool force);

}  // namespace talus::io
