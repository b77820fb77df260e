#pragma once
// What the Kokkos build behind this binary can do and what it runs on:
// version, execution spaces, the device's name and memory.
#include <string>
#include <vector>

namespace talus {

// "3.4.1" style version of the Kokkos talus was compiled against.
std::string kokkos_version();

// Execution spaces compiled in, the default (where kernels run) first.
std::vector<std::string> enabled_execution_spaces();

// Name of the default execution space ("OpenMP", "Cuda", "HIP", "Serial").
std::string default_execution_space();

// True when the default execution space runs on the host's cores (its
// memory is this machine's memory).
bool runs_on_host();

// What the kernels run on: the GPU's name (CUDA, HIP) or the host CPU's
// model ("unknown CPU" where the system does not say).
std::string device_name();
// The host CPU's model, whatever the backend.
std::string host_cpu_name();

// Memory of the device the kernels run on, in bytes: total and free now.
// 0 on a host backend (see io::available_host_bytes for the host's).
struct DeviceMemory {
  double total = 0;
  double free = 0;
};
DeviceMemory device_memory();

}  // namespace talus
