// --threads N, shared by the commands that step a scene: Kokkos takes it as
// its own thread count (app/main.cpp).
#include <cstdlib>
#include <string>

#include "app/commands.hpp"

namespace talus::app {

void add_threads_option(CLI::App& command, int& threads) {
  command.add_option("--threads", threads, "Host threads for the OpenMP backend (default: all)")
      ->check(CLI::Validator(
          [](std::string& value) {
            char* end = nullptr;
            const long n = std::strtol(value.c_str(), &end, 10);
            return end != value.c_str() && *end == '\0' && n >= 1 && n <= 65536
                       ? std::string()
                       : "a whole number of threads from 1 to 65536 is needed (got '" + value + "')";
          },
          "THREADS >= 1"));
}

}  // namespace talus::app
