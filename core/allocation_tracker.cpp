#include "core/allocation_tracker.hpp"

#include <Kokkos_Core.hpp>

#include <stdexcept>
#include <unordered_map>

namespace talus {

namespace {

struct TrackerState {
  bool active = false;
  std::unordered_map<const void*, std::pair<std::string, std::int64_t>> live;  // pointer -> space, bytes
  std::map<std::string, SpaceBytes> spaces;
};

TrackerState& state() {
  static TrackerState s;
  return s;
}

void allocated(const Kokkos::Tools::SpaceHandle space, const char*, const void* ptr, const std::uint64_t size) {
  const auto bytes = static_cast<std::int64_t>(size);
  state().live[ptr] = {space.name, bytes};
  SpaceBytes& s = state().spaces[space.name];
  s.now += bytes;
  if (s.now > s.peak) s.peak = s.now;
}

void deallocated(const Kokkos::Tools::SpaceHandle, const char*, const void* ptr, const std::uint64_t) {
  const auto it = state().live.find(ptr);
  if (it == state().live.end()) return;
  state().spaces[it->second.first].now -= it->second.second;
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

std::map<std::string, SpaceBytes> AllocationTracker::by_space() const { return state().spaces; }

std::int64_t AllocationTracker::peak_bytes(const std::string& space) const {
  const auto it = state().spaces.find(space);
  return it == state().spaces.end() ? 0 : it->second.peak;
}

}  // namespace talus
