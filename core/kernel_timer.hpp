#pragma once
// Time per kernel, by label, through Kokkos' tool callbacks: no tool library
// to load. While a KernelTimer is timing, every callback fences (Kokkos does
// not for callbacks set in-process), so on a GPU each kernel's time is its
// own run and not its launch; the fences cost time, so measure throughput
// with no timer running and per-kernel time in a separate window.
// Deep copies are timed too, as "deep_copy <destination> <- <source>" (their
// own time: a kernel that a copy launches, as the fill of a View with a value,
// has its own row), and profiling regions (Kokkos::Profiling::pushRegion) as
// "region <name>".
// One KernelTimer times at a time: the callbacks are process-wide.
#include <string>
#include <vector>

namespace talus {

struct KernelTime {
  std::string name;
  double seconds = 0;  // summed over calls
  long calls = 0;
  bool region = false;  // a profiling region (it contains kernels)
};

class KernelTimer {
 public:
  KernelTimer() = default;
  ~KernelTimer();
  KernelTimer(const KernelTimer&) = delete;
  KernelTimer& operator=(const KernelTimer&) = delete;

  // Installs the callbacks and clears earlier times. Throws
  // std::logic_error when another KernelTimer is timing.
  void start();
  void stop();
  // Kernels, copies and regions timed since start(), longest first.
  std::vector<KernelTime> times() const;

 private:
  bool timing_ = false;
};

}  // namespace talus
