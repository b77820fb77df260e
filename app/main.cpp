// talus: command line entry point. Subcommands are registered here; each one's
// work lives in its own file under app/.
#include <CLI/CLI.hpp>
#include <Kokkos_Core.hpp>

#include <iostream>
#include <sstream>

#include "app/version.hpp"
#include "kernels/backend_info.hpp"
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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"talus: discrete element method for sphero-polyhedral grains on Kokkos", "talus"};
  app.set_version_flag("--version", version_text());
  app.require_subcommand(0, 1);

  auto* selftest = app.add_subcommand("selftest", "Run a small kernel on the default execution space and check it");

  CLI11_PARSE(app, argc, argv);
  if (app.get_subcommands().empty()) {
    std::cout << app.help();
    return 0;
  }
  Kokkos::ScopeGuard kokkos(argc, argv);
  if (selftest->parsed()) return run_selftest();
  return 0;
}
