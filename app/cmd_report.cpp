// talus report (SWEEP_DIR | RUN_DIR...) [--out DIR] [--alpha-c-inf X] [--no-figures] [--heights H,...]
// The study's numbers and figures from many analysed runs: the runs of a
// sweep directory that are done (each with its id, series and overrides
// from the manifest), or run directories of `talus analyze`. This command
// lists them in OUT/runs.tsv and hands that to app/plots/report.py, which
// writes the CSV tables, the paper's figures and the finite-size-scaling fit
// (app/plots/README.md).
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <sys/wait.h>

#include "app/child_process.hpp"
#include "app/commands.hpp"
#include "app/version.hpp"
#include "io/atomic_file.hpp"
#include "io/scene_schema.hpp"
#include "io/sweep.hpp"

namespace talus::app {

namespace {

namespace fs = std::filesystem;

std::string tsv_field(std::string text) {
  for (char& c : text)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return text;
}

}  // namespace

CLI::App* add_report_command(CLI::App& app, ReportArguments& args) {
  auto* cmd = app.add_subcommand("report", "The study's tables and the paper's figures from a sweep directory (or "
                                           "analysed run directories): run-out per direction and class, Figs. 2-10, "
                                           "the finite-size-scaling fit");
  cmd->add_option("inputs", args.inputs, "A sweep directory, or run directories analysed by talus analyze")->required();
  cmd->add_option("--out", args.out, "Report directory (default: SWEEP_DIR/report, or ./report for run directories)");
  cmd->add_option("--alpha-c-inf", args.alpha_c_inf,
                  "alpha_c_inf of the finite-size scaling (default: fitted by minimising the collapse's scatter)");
  cmd->add_option("--heights", args.heights,
                  "Column heights (m, comma-separated) of the polar-histogram panels of Figs. 2-5 (default: four "
                  "spread over those present)");
  cmd->add_flag("--no-figures", args.no_figures, "Write the tables only");
  return cmd;
}

int report_command(const ReportArguments& args) {
  std::ostringstream runs;
  runs << "id\tseries\trun_dir\toverrides\n";
  std::string out = args.out;
  std::size_t listed = 0;
  std::error_code ec;
  const bool sweep = args.inputs.size() == 1 && fs::exists(io::manifest_path(args.inputs.front()), ec);
  try {
    if (sweep) {
      const std::string dir = args.inputs.front();
      if (out.empty()) out = (fs::path(dir) / "report").string();
      std::vector<std::string> not_done;
      for (const io::ManifestEntry& e : io::refresh_manifest(dir)) {
        if (e.state != io::RunState::Done) {
          not_done.push_back(e.id + " (" + io::state_name(e.state) + ")");
          continue;
        }
        std::string overrides;
        for (const auto& o : e.overrides) overrides += (overrides.empty() ? "" : " ") + o;
        runs << tsv_field(e.id) << "\t" << tsv_field(e.series) << "\t"
             << fs::absolute(io::run_directory(dir, e.id)).string() << "\t" << tsv_field(overrides) << "\n";
        ++listed;
      }
      if (!not_done.empty()) {
        std::cerr << "talus report: " << not_done.size() << " run(s) of " << dir
                  << " are not done and are left out:";
        for (std::size_t k = 0; k < not_done.size() && k < 20; ++k) std::cerr << (k ? ", " : " ") << not_done[k];
        std::cerr << (not_done.size() > 20 ? ", ..." : "") << " (talus sweep status " << dir << ")\n";
      }
    } else {
      if (out.empty()) out = "report";
      for (const std::string& run : args.inputs) {
        if (!fs::exists(fs::path(run) / "runout.json", ec)) {
          std::cerr << "talus report: " << run << " holds no runout.json: give a sweep directory (with manifest.tsv) "
                    << "or run directories analysed by `talus analyze`\n";
          return kExitBadScene;
        }
        const fs::path path = fs::absolute(run).lexically_normal();
        const std::string id = (path.has_filename() ? path : path.parent_path()).filename().string();
        runs << tsv_field(id) << "\t\t" << path.string() << "\t\n";
        ++listed;
      }
    }
  } catch (const io::SweepError& error) {
    std::cerr << "talus report: " << error.what() << "\n";
    return kExitBadScene;
  }
  if (listed == 0) {
    std::cerr << "talus report: no run is done yet in " << args.inputs.front() << " (talus sweep status "
              << args.inputs.front() << ")\n";
    return kExitFailure;
  }
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "talus report: cannot make the report directory " << out << ": " << ec.message() << "\n";
    return kExitFailure;
  }
  const std::string list = (fs::path(out) / "runs.tsv").string();
  io::write_text_atomically(list, runs.str());

  const fs::path script = fs::path(TALUS_SOURCE_DIR) / "app" / "plots" / "report.py";
  if (!fs::exists(script, ec)) {
    std::cerr << "talus report: " << script.string() << " is missing (this talus was built from " << TALUS_SOURCE_DIR
              << "; the report script lives in its source tree)\n";
    return kExitFailure;
  }
  // Debian's python3 carries numpy and matplotlib (cmake/bootstrap.sh); TALUS_PYTHON overrides.
  const char* chosen = std::getenv("TALUS_PYTHON");
  const std::string python = chosen ? chosen : (fs::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3");
  std::vector<std::string> command{python, script.string(), list, "--out", out};
  if (args.alpha_c_inf) command.insert(command.end(), {"--alpha-c-inf", io::schema::format_number(*args.alpha_c_inf)});
  if (!args.heights.empty()) command.insert(command.end(), {"--heights", args.heights});
  if (args.no_figures) command.push_back("--no-figures");
  std::cout << "report     " << listed << " run(s) listed in " << list << "\n" << std::flush;
  const int status = std::system(command_line(command).c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : kExitFailure;
  if (code == 2) return kExitBadScene;
  if (code != 0) {
    std::cerr << "talus report: " << command_line(command) << " failed (exit " << code
              << "); the report needs python3 with numpy and matplotlib\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace talus::app
