// Slurm scripts of a sweep directory.
#include "io/slurm_script.hpp"

#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <sys/stat.h>

#include "io/atomic_file.hpp"
#include "io/scene_schema.hpp"

namespace talus::io {

namespace {

namespace fs = std::filesystem;

std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void write_script(const std::string& path, const std::string& text) {
  write_text_atomically(path, text);
  ::chmod(path.c_str(), 0755);
}

}  // namespace

double slurm_time_seconds(const std::string& limit) {
  const std::string forms =
      "a Slurm time limit is MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM or D-HH:MM:SS (the --time of sbatch)";
  std::string rest = limit;
  double days = 0;
  const bool has_days = rest.find('-') != std::string::npos;
  std::vector<double> parts;
  auto number = [&](const std::string& s) {
    if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument("'" + limit + "' is no time limit: " + forms);
    return std::stod(s);
  };
  if (has_days) {
    days = number(rest.substr(0, rest.find('-')));
    rest = rest.substr(rest.find('-') + 1);
  }
  std::istringstream in(rest);
  for (std::string part; std::getline(in, part, ':');) parts.push_back(number(part));
  if (parts.empty() || parts.size() > 3) throw std::invalid_argument("'" + limit + "' is no time limit: " + forms);
  double seconds = 0;
  if (has_days) {  // D-HH[:MM[:SS]]
    const double scale[] = {3600, 60, 1};
    for (std::size_t i = 0; i < parts.size(); ++i) seconds += parts[i] * scale[i];
  } else if (parts.size() == 1) {  // MM
    seconds = parts[0] * 60;
  } else if (parts.size() == 2) {  // MM:SS
    seconds = parts[0] * 60 + parts[1];
  } else {  // HH:MM:SS
    seconds = parts[0] * 3600 + parts[1] * 60 + parts[2];
  }
  return days * 86400 + seconds;
}

std::string write_slurm_scripts(const std::string& dir_in, std::size_t runs, const SlurmOptions& o) {
  if (runs == 0) throw std::invalid_argument("the sweep has no runs");
  const double limit = slurm_time_seconds(o.time);
  if (limit <= 2 * o.margin_seconds)
    throw std::invalid_argument("--time " + o.time + " leaves no time to run beside --margin " +
                                schema::format_number(o.margin_seconds) + " s; a piece's limit must exceed twice the margin");
  const std::string dir = fs::absolute(dir_in).lexically_normal().string();
  const std::string slurm = dir + "/slurm";
  fs::create_directories(slurm + "/logs");

  std::ostringstream head;
  head << "#!/bin/bash\n";
  auto directive = [&](const std::string& d) { head << "#SBATCH " << d << "\n"; };
  std::ostringstream runs_script;
  {
    head.str("");
    head << "#!/bin/bash\n";
    directive("--job-name=talus-sweep");
    directive("--array=0-" + std::to_string(runs - 1));
    directive("--time=" + o.time);
    directive("--cpus-per-task=" + std::to_string(o.cpus_per_task));
    if (o.gpus_per_task > 0) directive("--gpus-per-task=" + std::to_string(o.gpus_per_task));
    if (!o.partition.empty()) directive("--partition=" + o.partition);
    if (!o.account.empty()) directive("--account=" + o.account);
    directive("--requeue");
    directive("--open-mode=append");
    directive("--output=" + slurm + "/logs/run_%a.out");
    runs_script << head.str()
                << "# One run of the sweep a task (the manifest's line SLURM_ARRAY_TASK_ID), in pieces: a piece\n"
                   "# stops with a checkpoint " << schema::format_number(o.margin_seconds)
                << " s before the task's time limit and requeues the task;\n"
                   "# the next piece resumes from the checkpoint, bit for bit. Written by talus sweep slurm.\n"
                   "set -u\n"
                   "talus=" << quoted(o.talus) << "\n"
                   "dir=" << quoted(dir) << "\n"
                   "margin=" << schema::format_number(o.margin_seconds) << "\n"
                   "# The limit this task has left (squeue's %L: [D-]HH:MM:SS, MM:SS), asked of this array\n"
                   "# element (the bare job id of one element names the whole array); the sbatch limit if\n"
                   "# squeue says nothing usable (INVALID past the limit).\n"
                   "left=" << static_cast<long>(limit) << "\n"
                   "l=$(squeue -h -j \"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}\" -o %L 2>/dev/null | head -n 1)\n"
                   "if [[ $l =~ ^(([0-9]+)-)?([0-9]+)(:([0-9]+))?(:([0-9]+))?$ ]]; then\n"
                   "  d=${BASH_REMATCH[2]:-0} a=${BASH_REMATCH[3]} b=${BASH_REMATCH[5]} c=${BASH_REMATCH[7]}\n"
                   "  if [ -n \"$c\" ]; then s=$((10#$a * 3600 + 10#$b * 60 + 10#$c)); elif [ -n \"$b\" ]; then s=$((10#$a * 60 + 10#$b)); else s=$((10#$a * 60)); fi\n"
                   "  [ -n \"${BASH_REMATCH[1]}\" ] && [ -z \"$b\" ] && s=$((10#$a * 3600))\n"
                   "  left=$((10#$d * 86400 + s))\n"
                   "fi\n"
                   "stop_after=$((left - margin))\n"
                   "[ \"$stop_after\" -lt 1 ] && stop_after=1\n"
                   "echo \"== task $SLURM_ARRAY_TASK_ID (job $SLURM_JOB_ID, restart ${SLURM_RESTART_COUNT:-0}) on $(hostname): $left s left, stopping after $stop_after s\"\n"
                   "\"$talus\" sweep task \"$dir\" --index \"$SLURM_ARRAY_TASK_ID\" --stop-after \"$stop_after\""
                << (o.gpus_per_task > 0 ? "" : " --threads \"${SLURM_CPUS_PER_TASK:-1}\"") << "\n"
                << "rc=$?\n"
                   "if [ \"$rc\" -eq 75 ]; then\n"
                   "  # Stopped on time with a checkpoint: the same task again, resuming (Slurm signals\n"
                   "  # this script at once; nothing is left to do here).\n"
                   "  scontrol requeue \"${SLURM_ARRAY_JOB_ID}_${SLURM_ARRAY_TASK_ID}\" && exit 0\n"
                   "  echo \"talus sweep: cannot requeue; run this task again to resume (talus sweep status $dir)\"\n"
                   "fi\n"
                   "exit \"$rc\"\n";
  }
  std::ostringstream report_script;
  {
    head.str("");
    head << "#!/bin/bash\n";
    directive("--job-name=talus-sweep-report");
    directive("--time=01:00:00");
    directive("--cpus-per-task=1");
    if (!o.partition.empty()) directive("--partition=" + o.partition);
    if (!o.account.empty()) directive("--account=" + o.account);
    directive("--output=" + slurm + "/logs/report.out");
    report_script << head.str() << "# After the whole array: the sweep's state and its report. Written by talus sweep slurm.\n"
                  << "set -u\n"
                  << quoted(o.talus) << " sweep status " << quoted(dir) << "\n"
                  << quoted(o.talus) << " report " << quoted(dir) << "\n";
  }
  std::ostringstream submit;
  submit << "#!/bin/bash\n"
            "# Submits the sweep's job array and, dependent on it, the report. Written by talus sweep slurm.\n"
            "set -euo pipefail\n"
            "array=$(sbatch --parsable " << quoted(slurm + "/runs.sbatch") << ")\n"
            "array=${array%%;*}\n"
            "report=$(sbatch --parsable --dependency=afterany:\"$array\" " << quoted(slurm + "/report.sbatch") << ")\n"
            "echo \"submitted: job array $array (" << runs << " runs), report job ${report%%;*} after it\"\n";
  write_script(slurm + "/runs.sbatch", runs_script.str());
  write_script(slurm + "/report.sbatch", report_script.str());
  write_script(slurm + "/submit.sh", submit.str());
  std::ostringstream message;
  message << "wrote      " << slurm << "/runs.sbatch (" << runs << " array tasks, " << o.time << " a piece, "
          << o.cpus_per_task << " CPU" << (o.gpus_per_task > 0 ? ", " + std::to_string(o.gpus_per_task) + " GPU" : "")
          << " each), " << slurm << "/report.sbatch, " << slurm << "/submit.sh\n"
          << "submit     bash " << quoted(slurm + "/submit.sh") << "\n"
          << "watch      " << o.talus << " sweep status " << quoted(dir) << "\n";
  return message.str();
}

}  // namespace talus::io
