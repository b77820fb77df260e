#pragma once
// What the Kokkos build behind this binary can do: version and execution spaces.
#include <string>
#include <vector>

namespace talus {

// "3.4.1" style version of the Kokkos talus was compiled against.
std::string kokkos_version();

// Execution spaces compiled in, the default (where kernels run) first.
std::vector<std::string> enabled_execution_spaces();

// Name of the default execution space ("OpenMP", "Cuda", "HIP", "Serial").
std::string default_execution_space();

}  // namespace talus
