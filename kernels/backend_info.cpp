#include "kernels/backend_info.hpp"

#include <kernels/compat.hpp>
#include <kernels/config.hpp>

#include <cstdio>
#include <fstream>

#if defined(KOKKOS_ENABLE_CUDA)
#include <cuda_runtime.h>
#elif defined(KOKKOS_ENABLE_HIP)
#include <hip/hip_runtime.h>
#endif

namespace talus {

std::string kokkos_version() {
  char text[32];
  std::snprintf(text, sizeof text, "%d.%d.%02d", TALUS_KOKKOS_VERSION_MAJOR, TALUS_KOKKOS_VERSION_MINOR,
                TALUS_KOKKOS_VERSION_PATCH);
  return text;
}

std::string default_execution_space() { return ExecSpace::name(); }

bool runs_on_host() {
  const std::string space = default_execution_space();
  return space == "OpenMP" || space == "Serial" || space == "Threads";
}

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

std::string host_cpu_name() {
  std::ifstream cpuinfo("/proc/cpuinfo");
  std::string line;
  while (std::getline(cpuinfo, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) break;
    const std::size_t start = line.find_first_not_of(" \t", colon + 1);
    return start == std::string::npos ? std::string("unknown CPU") : line.substr(start);
  }
  return "unknown CPU";
}

// The device Kokkos initialised is the current one of the runtime.
std::string device_name() {
#if defined(KOKKOS_ENABLE_CUDA)
  if (default_execution_space() == "Cuda") {
    int device = 0;
    cudaDeviceProp prop;
    if (cudaGetDevice(&device) == cudaSuccess && cudaGetDeviceProperties(&prop, device) == cudaSuccess)
      return prop.name;
    return "unknown CUDA device";
  }
#elif defined(KOKKOS_ENABLE_HIP)
  if (default_execution_space() == "HIP") {
    int device = 0;
    hipDeviceProp_t prop;
    if (hipGetDevice(&device) == hipSuccess && hipGetDeviceProperties(&prop, device) == hipSuccess) return prop.name;
    return "unknown HIP device";
  }
#endif
  return host_cpu_name();
}

DeviceMemory device_memory() {
  DeviceMemory m;
#if defined(KOKKOS_ENABLE_CUDA)
  std::size_t free_bytes = 0, total_bytes = 0;
  if (default_execution_space() == "Cuda" && cudaMemGetInfo(&free_bytes, &total_bytes) == cudaSuccess)
    m = {static_cast<double>(total_bytes), static_cast<double>(free_bytes)};
#elif defined(KOKKOS_ENABLE_HIP)
  std::size_t free_bytes = 0, total_bytes = 0;
  if (default_execution_space() == "HIP" && hipMemGetInfo(&free_bytes, &total_bytes) == hipSuccess)
    m = {static_cast<double>(total_bytes), static_cast<double>(free_bytes)};
#endif
  return m;
}

}  // namespace talus
