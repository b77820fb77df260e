#pragma once
// The Slurm job array of a planned sweep directory (io/sweep.hpp):
//   DIR/slurm/runs.sbatch    one array task per run of the manifest; each
//                            task runs its run in pieces: a piece stops with a
//                            checkpoint `margin` seconds before the task's time
//                            limit and requeues the task, the next piece
//                            resumes from the checkpoint
//   DIR/slurm/report.sbatch  after the whole array: sweep status and report
//   DIR/slurm/submit.sh      submits both (the report dependent on the array)
// Slurm is the engine: the scripts only call `talus sweep task`.
#include <cstddef>
#include <string>

namespace talus::io {

struct SlurmOptions {
  std::string talus;          // the executable the tasks run (absolute path)
  std::string partition;      // "" : the cluster's default
  std::string account;
  std::string time = "24:00:00";  // each piece's limit, as sbatch takes it
  int gpus_per_task = 0;
  int cpus_per_task = 1;
  double margin_seconds = 300;
};

// Seconds of a Slurm time limit ("MM", "MM:SS", "HH:MM:SS", "D-HH",
// "D-HH:MM", "D-HH:MM:SS"); throws std::invalid_argument naming the forms.
double slurm_time_seconds(const std::string& limit);

// Writes the three scripts; returns what to tell the user (how to submit).
std::string write_slurm_scripts(const std::string& dir, std::size_t runs, const SlurmOptions& options);

}  // namespace talus::io
