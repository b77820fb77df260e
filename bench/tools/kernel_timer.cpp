// A Kokkos Tools library that times every kernel by name and prints a table
// at Kokkos::finalize (stderr): where a run's time goes, per kernel, on any
// backend, without a vendor profiler.
//
//   KOKKOS_PROFILE_LIBRARY=build/x/bench/libtalus_kernel_timer.so talus ...
//
// The time of a kernel is the wall time from its launch to its end callback.
// On an asynchronous backend (CUDA, HIP) a launch returns before the kernel
// ends, so set CUDA_LAUNCH_BLOCKING=1 (HIP_LAUNCH_BLOCKING=1) to make each
// launch wait: the table then holds the kernels' own times (plus a few us of
// launch each), at the price of the overlap that asynchrony gives. On OpenMP
// the times are exact as they are. Deep copies are timed too, under
// "deep_copy <destination> <- <source>".
// Only the C interface of Kokkos Tools is used (no Kokkos headers), so one
// build serves Kokkos 3, 4 and 5.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

struct KernelTotal {
  double seconds = 0;
  long calls = 0;
};

struct Open {
  std::string name;
  Clock::time_point start;
};

std::map<std::string, KernelTotal>& totals() {
  static std::map<std::string, KernelTotal> t;
  return t;
}
std::map<std::uint64_t, Open>& open_events() {
  static std::map<std::uint64_t, Open> o;
  return o;
}
Clock::time_point& first_event() {
  static Clock::time_point t = Clock::now();
  return t;
}

void begin(const std::string& name, std::uint64_t* id) {
  static std::uint64_t next = 0;
  *id = next++;
  open_events()[*id] = Open{name, Clock::now()};
}

void end(std::uint64_t id) {
  const Clock::time_point now = Clock::now();
  const auto it = open_events().find(id);
  if (it == open_events().end()) return;
  KernelTotal& t = totals()[it->second.name];
  t.seconds += std::chrono::duration<double>(now - it->second.start).count();
  ++t.calls;
  open_events().erase(it);
}

}  // namespace

struct SpaceHandle {
  char name[64];
};

extern "C" {

void kokkosp_init_library(int, std::uint64_t, std::uint32_t, void*) { first_event() = Clock::now(); }

void kokkosp_finalize_library() {
  const double wall = std::chrono::duration<double>(Clock::now() - first_event()).count();
  std::vector<std::pair<std::string, KernelTotal>> rows(totals().begin(), totals().end());
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a.second.seconds > b.second.seconds; });
  double timed = 0;
  for (const auto& r : rows) timed += r.second.seconds;
  std::fprintf(stderr, "\nkernel timer: %.3f s in kernels and copies of %.3f s since Kokkos started\n", timed, wall);
  std::fprintf(stderr, "%10s %7s %10s %12s  %s\n", "seconds", "share", "calls", "us per call", "kernel");
  for (const auto& r : rows) {
    if (r.second.seconds < 1e-4 * timed) continue;
    std::fprintf(stderr, "%10.4f %6.1f%% %10ld %12.1f  %s\n", r.second.seconds, 100 * r.second.seconds / timed,
                 r.second.calls, 1e6 * r.second.seconds / r.second.calls, r.first.c_str());
  }
}

void kokkosp_begin_parallel_for(const char* name, std::uint32_t, std::uint64_t* id) { begin(name, id); }
void kokkosp_end_parallel_for(std::uint64_t id) { end(id); }
void kokkosp_begin_parallel_reduce(const char* name, std::uint32_t, std::uint64_t* id) { begin(name, id); }
void kokkosp_end_parallel_reduce(std::uint64_t id) { end(id); }
void kokkosp_begin_parallel_scan(const char* name, std::uint32_t, std::uint64_t* id) { begin(name, id); }
void kokkosp_end_parallel_scan(std::uint64_t id) { end(id); }

namespace {
std::uint64_t open_copy = 0;
}
void kokkosp_begin_deep_copy(SpaceHandle dst, const char* dst_name, const void*, SpaceHandle src,
                             const char* src_name, const void*, std::uint64_t) {
  begin(std::string("deep_copy ") + dst.name + ":" + dst_name + " <- " + src.name + ":" + src_name, &open_copy);
}
void kokkosp_end_deep_copy() { end(open_copy); }

}  // extern "C"
