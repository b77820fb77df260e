#include "kernels/backend_info.hpp"

#include <kernels/compat.hpp>
#include <kernels/config.hpp>

#include <cstdio>

namespace talus {

std::string kokkos_version() {
  char text[32];
  std::snprintf(text, sizeof text, "%d.%d.%02d", TALUS_KOKKOS_VERSION_MAJOR, TALUS_KOKKOS_VERSION_MINOR,
                TALUS_KOKKOS_VERSION_PATCH);
  return text;
}

std::string default_execution_space() { return ExecSpace::name(); }

std::vector<std::string> enabled_execution_spaces() {
  std::vector<std::string> spaces{default_execution_space()};
  auto add = [&](const std::string& name) {
    if (name != spaces.front()) spaces.push_back(name);
  };
#ifdef KOKKOS_ENABLE_CUDA
  add("Cuda");
#endif
#ifdef KOKKOS_ENABLE_HIP
  add("HIP");
#endif
#ifdef KOKKOS_ENABLE_OPENMP
  add("OpenMP");
#endif
#ifdef KOKKOS_ENABLE_THREADS
  add("Threads");
#endif
#ifdef KOKKOS_ENABLE_SERIAL
  add("Serial");
#endif
  return spaces;
}

}  // namespace talus
