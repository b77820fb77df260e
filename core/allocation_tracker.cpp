#include "core/allocation_tracker.hpp"

#include <Kokkos_Core.hpp>

#include <stdexcept>
#include <unordered_map>

namespace talus {

namespace {

struct Live {
  std::string space, label;
  std::int64_t bytes = 0;
};

struct TrackerState {
  bool active = false;
  std::unordered_map<const void*, Live> live;
  std::map<std::string, SpaceBytes> spaces;
  std::map<std::string, std::map<std::string, std::int64_t>> at_peak;  // space -> label -> bytes
};

std::map<std::string, std::int64_t> held(const TrackerState& s, const std::string& space) {
  std::map<std::string, std::int64_t> labels;
  for (const auto& [ptr, a] : s.live)
    if (a.space == space) labels[a.label] += a.bytes;
  return labels;
}

TrackerState& state() {
  static TrackerState s;
  return s;
}

void allocated(const Kokkos::Tools::SpaceHandle space, const char* label, const void* ptr, const std::uint64_t size) {
  const auto bytes = static_cast<std::int64_t>(size);
  state().live[ptr] = {space.name, label, bytes};
  SpaceBytes& s = state().spaces[space.name];
  s.now += bytes;
  // The snapshot is taken only where the peak grows by 1 % or more: a run
  // allocates a few hundred Views, so this costs little and lands within 1 %.
  if (s.now > s.peak) {
    if (s.now >= s.peak + s.peak / 100) state().at_peak[space.name] = held(state(), space.name);
    s.peak = s.now;
  }
}

void deallocated(const Kokkos::Tools::SpaceHandle, const char*, const void* ptr, const std::uint64_t) {
  const auto it = state().live.find(ptr);
  if (it == state().live.end()) return;
  state().spaces[it->second.space].now -= it->second.bytes;
  state().live.erase(it);
}

}  // namespace

AllocationTracker::~AllocationTracker() { stop(); }

void AllocationTracker::start() {
  if (tracking_) return;
  if (state().active) throw std::logic_error("AllocationTracker: another tracker is tracking");
  state() = TrackerState{};
  state().active = true;
  tracking_ = true;
  Kokkos::Tools::Experimental::set_allocate_data_callback(allocated);
  Kokkos::Tools::Experimental::set_deallocate_data_callback(deallocated);
}

void AllocationTracker::stop() {
  if (!tracking_) return;
  Kokkos::Tools::Experimental::set_allocate_data_callback(nullptr);
  Kokkos::Tools::Experimental::set_deallocate_data_callback(nullptr);
  state().active = false;
  tracking_ = false;
}

std::map<std::string, std::int64_t> AllocationTracker::at_peak(const std::string& space) const {
  const auto it = state().at_peak.find(space);
  return it == state().at_peak.end() ? std::map<std::string, std::int64_t>{} : it->second;
}

std::int64_t AllocationTracker::peak_bytes(const std::string& space) const {
  const auto it = state().spaces.find(space);
  return it == state().spaces.end() ? 0 : it->second.peak;
}

}  // namespace talus
