#pragma once
// The accuracy-cost study's findings (bench/accuracy/README.md), as
// bench/accuracy/study.py report writes them to findings.toml: for each
// setting of a knob, its steps and core-seconds to rest and the change of
// the run-out (R_inf along edges and vertices, the deposit's height) from
// the reference, paired by seed, with its spread. talus inspect and talus run
// tell a column scene whose settings the study covered what the next
// cheaper and the next dearer setting cost and change, and which of them
// the watchdog stopped as unstable.
#include <optional>
#include <string>
#include <vector>

#include "io/scene.hpp"

namespace talus::io {

struct StudySetting {
  std::string name, knob, parameter;  // parameter: kn_ratio, safety, dt_rule, restitution, sphero
  double value = 0;                   // numeric parameters
  std::string text;                   // dt_rule's value ("min", "mean", "percentile")
  int seeds = 0;
  double steps = 0, core_seconds = 0;
  double edge_change = 0, edge_spread = 0, vertex_change = 0, vertex_spread = 0;  // % from the reference
  // study.py stability: of probed_seeds runs of the collapse's first
  // probe_duration seconds, how many the watchdog stopped (none probed: 0, 0).
  int probed_seeds = 0, stopped_seeds = 0;
  double probe_duration = 0;
};

struct AccuracyFindings {
  std::string path, scale;
  double column_side = 0, column_height = 0, cell_size = 0;
  double scatter_edge = 0, scatter_vertex = 0;  // the reference's std / mean over seeds, %
  std::vector<StudySetting> references;         // one per parameter: the reference's value of it
  std::vector<StudySetting> settings;
};

// TALUS_ACCURACY_FINDINGS, else SOURCE_DIR/bench/accuracy/cpu_scale/findings.toml.
std::string accuracy_findings_path(const std::string& source_dir);
// None where the file does not exist; throws std::runtime_error naming the
// file and the key where it is malformed.
std::optional<AccuracyFindings> read_accuracy_findings(const std::string& path);

// Lines ("study      ...") for a scene with one column generator whose
// settings the study covered, one per knob; empty otherwise.
std::string format_study_neighbours(const AccuracyFindings& findings, const Scene& scene);

}  // namespace talus::io
