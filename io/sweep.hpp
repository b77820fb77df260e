#pragma once
// Sweeps: a sweep file names scene files and axes of --set overrides (and
// seeds); it expands into one run per point of each series' grid. A sweep
// directory holds the plan and every run:
//   DIR/sweep.toml        the sweep file, as read (the directory's identity)
//   DIR/manifest.tsv      one line per run: id, state, grains, predicted steps
//                         and cost, scene hash, overrides, reason
//   DIR/scenes/ID.toml    each run's resolved scene (the overrides applied)
//   DIR/runs/ID/          each run's `talus run` output and run-out analysis
//   DIR/state/ID          each run's state
//   DIR/logs/ID.log       what the run and its analysis printed
// A run's state lives in its own state file, written by the one process that
// runs it (a local `talus sweep run` or a Slurm task): the manifest is a view
// of those files, rewritten from them, so no two processes write one file.
// The sweep file, the directory and the states: docs/sweeps.md.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus::io {

// A sweep file or directory that cannot be used: the message names the
// file, the line and the key, and what to do.
class SweepError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SweepAxis {
  std::string key;                  // a scene key path, as --set takes it
  std::string label;                // in run ids (default: the key's last part)
  std::vector<std::string> values;  // TOML text of each value
  int line = 0;
};

struct SweepSeries {
  std::string name;                 // run ids start with it
  std::string scene;                // the scene file, as the sweep file names it
  std::string scene_path;           // the same, relative to the working directory
  std::vector<std::string> set;     // fixed overrides, "key=value"
  std::vector<std::string> seeds;   // simulation.seed values (none: the scene's own)
  std::vector<SweepAxis> axes;      // the grid, outermost first
  int line = 0;
};

struct SweepFile {
  std::string path;
  std::string text;                 // the file as read
  std::string description;
  std::vector<SweepSeries> series;
};

struct SweepRun {
  std::string id;                   // unique, [A-Za-z0-9._-]
  std::string series;
  std::string scene_path;
  std::vector<std::string> overrides;  // the series' set, then one per axis, then the seed
  std::string where;                // "FILE line N (series NAME)", for messages
};

SweepFile read_sweep_file(const std::string& path);
// Every run of every series, in order: series by series, the last axis
// varying fastest, seeds innermost.
std::vector<SweepRun> expand_sweep(const SweepFile& sweep);

enum class RunState { Pending, Running, Stopped, Done, Failed };
std::string state_name(RunState state);

struct ManifestEntry {
  std::string id;
  std::string series;
  RunState state = RunState::Pending;
  std::int64_t grains = 0;
  std::int64_t steps = 0;           // planned (at most, for end = rest)
  double predicted_seconds = -1;    // < 0: no measurement of this device to predict from
  std::string scene_hash;
  std::vector<std::string> overrides;
  std::string reason;               // why it failed or stopped; where it runs
};

// The directory's files.
std::string sweep_copy_path(const std::string& dir);
std::string manifest_path(const std::string& dir);
std::string run_scene_path(const std::string& dir, const std::string& id);
std::string run_directory(const std::string& dir, const std::string& id);
std::string run_log_path(const std::string& dir, const std::string& id);
std::string run_state_path(const std::string& dir, const std::string& id);

// Refuses a directory made from another sweep file (comments aside), naming
// the first line that differs. False if DIR holds no sweep yet.
bool check_sweep_directory(const std::string& dir, const SweepFile& sweep);

// The manifest as a tab-separated table with a header line (no tab or
// newline inside a field), written atomically; and read back.
void write_manifest(const std::string& dir, const std::vector<ManifestEntry>& entries);
std::vector<ManifestEntry> read_manifest(const std::string& dir);

// A run's state file: "STATE<TAB>REASON". Missing: pending.
struct StateRecord {
  RunState state = RunState::Pending;
  std::string reason;
};
StateRecord read_run_state(const std::string& dir, const std::string& id);
void write_run_state(const std::string& dir, const std::string& id, RunState state, const std::string& reason);

// The manifest with each run's state taken from its state file.
std::vector<ManifestEntry> refresh_manifest(const std::string& dir);

// "12 runs: 3 done, 1 running, 7 pending, 1 failed".
std::string state_counts(const std::vector<ManifestEntry>& entries);

}  // namespace talus::io
