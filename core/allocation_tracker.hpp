#pragma once
// Bytes held by Kokkos allocations, per memory space ("Host", "Cuda",
// "CudaUVM", "HIP", ...): now and at the peak since start(), through Kokkos'
// allocation callbacks. Allocations made before start() are not seen (their
// release is ignored), so start it before the engine is built. It adds no
// fence and no kernel-side cost. One tracker at a time: the callbacks are
// process-wide.
#include <cstdint>
#include <map>
#include <string>

namespace talus {

struct SpaceBytes {
  std::int64_t now = 0;
  std::int64_t peak = 0;
};

class AllocationTracker {
 public:
  AllocationTracker() = default;
  ~AllocationTracker();
  AllocationTracker(const AllocationTracker&) = delete;
  AllocationTracker& operator=(const AllocationTracker&) = delete;

  // Throws std::logic_error when another tracker is tracking.
  void start();
  void stop();
  // The peak of one space (0 if it held nothing).
  std::int64_t peak_bytes(const std::string& space) const;
  // The allocations of `space` held at its peak: label -> bytes (a label
  // allocated several times is summed).
  std::map<std::string, std::int64_t> at_peak(const std::string& space) const;

 private:
  bool tracking_ = false;
};

}  // namespace talus
