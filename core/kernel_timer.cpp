#include "core/kernel_timer.hpp"

#include <Kokkos_Core.hpp>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <map>
#include <stdexcept>

namespace talus {

namespace {

using Clock = std::chrono::steady_clock;

struct Open {
  std::string name;
  Clock::time_point start;
};

// The callbacks' state: one timer at a time, on the thread that launches.
struct TimerState {
  bool active = false;
  std::uint64_t next_id = 0;
  std::map<std::uint64_t, Open> open;
  std::vector<Open> regions;
  Open copy;
  bool copying = false;
  double inside_copy = 0;  // s of kernels launched by the open deep copy (a fill)
  std::map<std::string, KernelTime> totals;
};

TimerState& state() {
  static TimerState s;
  return s;
}

double add(const std::string& name, Clock::time_point start, bool region, double less = 0) {
  KernelTime& t = state().totals[name];
  t.name = name;
  t.region = region;
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  t.seconds += seconds - less;
  ++t.calls;
  return seconds;
}

// Each callback fences first: Kokkos fences around kernels for a tool loaded
// as a library, not for callbacks set in-process (Kokkos 3.4 leaves
// requires_global_fencing false then), and without the fence a GPU kernel's
// end would mark its launch, and the next blocking kernel would carry the
// queue's time.
void begin_kernel(const char* name, const std::uint32_t, std::uint64_t* id) {
  Kokkos::fence();
  *id = state().next_id++;
  state().open[*id] = Open{name, Clock::now()};
}

void end_kernel(const std::uint64_t id) {
  Kokkos::fence();
  const auto it = state().open.find(id);
  if (it == state().open.end()) return;
  const double seconds = add(it->second.name, it->second.start, false);
  if (state().copying) state().inside_copy += seconds;
  state().open.erase(it);
}

void push_region(const char* name) {
  Kokkos::fence();
  state().regions.push_back(Open{std::string("region ") + name, Clock::now()});
}

void pop_region() {
  Kokkos::fence();
  if (state().regions.empty()) return;
  add(state().regions.back().name, state().regions.back().start, true);
  state().regions.pop_back();
}

void begin_copy(Kokkos::Tools::SpaceHandle destination, const char*, const void*, Kokkos::Tools::SpaceHandle source,
                const char*, const void*, std::uint64_t) {
  Kokkos::fence();
  state().copy = Open{std::string("deep_copy ") + destination.name + " <- " + source.name, Clock::now()};
  state().copying = true;
  state().inside_copy = 0;
}

// A copy's own time: without the kernels it launched, which have rows of their own.
void end_copy() {
  Kokkos::fence();
  add(state().copy.name, state().copy.start, false, state().inside_copy);
  state().copying = false;
}

void install(bool on) {
  namespace tools = Kokkos::Tools::Experimental;
  tools::set_begin_parallel_for_callback(on ? begin_kernel : nullptr);
  tools::set_begin_parallel_reduce_callback(on ? begin_kernel : nullptr);
  tools::set_begin_parallel_scan_callback(on ? begin_kernel : nullptr);
  tools::set_end_parallel_for_callback(on ? end_kernel : nullptr);
  tools::set_end_parallel_reduce_callback(on ? end_kernel : nullptr);
  tools::set_end_parallel_scan_callback(on ? end_kernel : nullptr);
  tools::set_push_region_callback(on ? push_region : nullptr);
  tools::set_pop_region_callback(on ? pop_region : nullptr);
  tools::set_begin_deep_copy_callback(on ? begin_copy : nullptr);
  tools::set_end_deep_copy_callback(on ? end_copy : nullptr);
}

}  // namespace

KernelTimer::~KernelTimer() { stop(); }

void KernelTimer::start() {
  if (timing_) return;
  if (state().active) throw std::logic_error("KernelTimer: another timer is timing (the callbacks are process-wide)");
  Kokkos::fence();
  state() = TimerState{};
  state().active = true;
  timing_ = true;
  install(true);
}

void KernelTimer::stop() {
  if (!timing_) return;
  Kokkos::fence();
  install(false);
  state().active = false;
  timing_ = false;
}

std::vector<KernelTime> KernelTimer::times() const {
  std::vector<KernelTime> rows;
  for (const auto& [name, t] : state().totals) rows.push_back(t);
  std::sort(rows.begin(), rows.end(), [](const KernelTime& a, const KernelTime& b) {
    return a.seconds != b.seconds ? a.seconds > b.seconds : a.name < b.name;
  });
  return rows;
}

}  // namespace talus
