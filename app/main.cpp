// talus: command line entry point. Subcommands are registered here; each one's
// work lives in its own file under app/.
#include <CLI/CLI.hpp>
#include <Kokkos_Core.hpp>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "app/commands.hpp"
#include "app/version.hpp"
#include "io/scene_schema.hpp"
#include "kernels/backend_info.hpp"
#include "kernels/compat.hpp"
#include "kernels/config.hpp"

namespace {

std::string version_text() {
  std::ostringstream out;
  out << "talus " << TALUS_VERSION << "\n"
      << "Kokkos " << talus::kokkos_version() << "\n"
      << "execution spaces:";
  for (const auto& space : talus::enabled_execution_spaces()) out << " " << space;
  out << " (default: " << talus::default_execution_space() << ")";
  return out.str();
}

// Runs one reduction on the default execution space and checks it: proves that
// the backend (and the GPU, if any) works before a long job is started.
int run_selftest() {
  const long n = 1 << 20;
  double sum = 0.0;
  Kokkos::parallel_reduce(
      "talus::selftest", Kokkos::RangePolicy<talus::ExecSpace>(0, n),
      KOKKOS_LAMBDA(const long i, double& acc) { acc += static_cast<double>(i); }, sum);
  const double expected = 0.5 * static_cast<double>(n) * static_cast<double>(n - 1);
  std::cout << "selftest on " << talus::default_execution_space() << ": sum of 0.." << n - 1 << " = "
            << sum << (sum == expected ? " (correct)" : " (WRONG)") << "\n";
  return sum == expected ? 0 : 1;
}

// Standard output is talus' results (inspect --json is read by programs);
// Kokkos prints its start-up notes there with printf (OpenMP's OMP_PROC_BIND
// warning, for one). While this lives, standard output goes to standard error.
class StartupNotesToStderr {
 public:
  StartupNotesToStderr() : saved_((std::fflush(stdout), ::dup(STDOUT_FILENO))) {
    if (saved_ >= 0) ::dup2(STDERR_FILENO, STDOUT_FILENO);
  }
  ~StartupNotesToStderr() {
    std::fflush(stdout);
    if (saved_ >= 0) {
      ::dup2(saved_, STDOUT_FILENO);
      ::close(saved_);
    }
  }
  StartupNotesToStderr(const StartupNotesToStderr&) = delete;
  StartupNotesToStderr& operator=(const StartupNotesToStderr&) = delete;

 private:
  int saved_;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"talus: discrete element method for sphero-polyhedral grains on Kokkos", "talus"};
  app.set_version_flag("--version", version_text());
  app.require_subcommand(0, 1);

  auto* selftest = app.add_subcommand("selftest", "Run a small kernel on the default execution space and check it");
  talus::app::RunArguments run_args;
  auto* run = talus::app::add_run_command(app, run_args);
  talus::app::BenchArguments bench_args;
  auto* bench = talus::app::add_bench_command(app, bench_args);
  talus::app::InspectArguments inspect_args;
  auto* inspect = talus::app::add_inspect_command(app, inspect_args);
  talus::app::AnalyzeArguments analyze_args;
  auto* analyze = talus::app::add_analyze_command(app, analyze_args);
  talus::app::ReportArguments report_args;
  auto* report = talus::app::add_report_command(app, report_args);
  talus::app::SweepArguments sweep_args;
  auto* sweep = talus::app::add_sweep_command(app, sweep_args);
  auto* reference = talus::app::add_scene_reference_command(app);

  // A first word that names no command: the nearest one, rather than CLI11's
  // "argument was not expected".
  if (argc > 1 && argv[1][0] != '-') {
    std::vector<std::string> names;
    for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) names.push_back(sub->get_name());
    if (std::find(names.begin(), names.end(), argv[1]) == names.end()) {
      std::string list;
      for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
      std::cerr << "talus: unknown command '" << argv[1] << "' (did you mean '"
                << talus::io::schema::nearest(argv[1], names) << "'?); the commands: " << list
                << " (talus --help)\n";
      return talus::app::kExitUsage;
    }
  }
  CLI11_PARSE(app, argc, argv);
  if (app.get_subcommands().empty()) {
    std::cout << app.help();
    return 0;
  }
  if (reference->parsed()) return talus::app::scene_reference_command();
  if (analyze->parsed()) return talus::app::analyze_command(analyze_args);  // host only: no Kokkos
  if (report->parsed()) return talus::app::report_command(report_args);
  if (sweep->parsed() && !talus::app::sweep_needs_kokkos(sweep_args)) return talus::app::sweep_command(sweep_args);
  // Kokkos takes its own options from this argument list; --threads becomes one.
  std::vector<std::string> kokkos_args{argv[0]};
  const int threads = run->parsed() ? run_args.threads : bench->parsed() ? bench_args.threads : 0;
  if (threads > 0) kokkos_args.push_back(talus::compat::threads_argument(threads));
  std::vector<char*> kokkos_argv;
  for (auto& a : kokkos_args) kokkos_argv.push_back(a.data());
  int kokkos_argc = static_cast<int>(kokkos_argv.size());
  std::optional<Kokkos::ScopeGuard> kokkos;
  {
    const StartupNotesToStderr notes;
    kokkos.emplace(kokkos_argc, kokkos_argv.data());
  }
  if (selftest->parsed()) return run_selftest();
  if (run->parsed()) return talus::app::run_command(run_args);
  if (bench->parsed()) return talus::app::bench_command(bench_args);
  if (inspect->parsed()) return talus::app::inspect_command(inspect_args);
  if (sweep->parsed()) return talus::app::sweep_command(sweep_args);
  return 0;
}
