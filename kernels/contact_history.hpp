#pragma once
// Tangential spring displacement of each candidate pair, stored in the pair's
// slot. When the pair list is rebuilt, the history of a grain pair present in
// both lists is carried into its new slot (matched by the pair (i, j); rows
// are sorted, so the match is a binary search); a new pair starts at zero. A
// contact that ends is zeroed by the contact law, so only touching pairs carry
// history.
//
// Capacity is fixed at construction: a list with more pairs than the buffer
// holds is an error whose message states the number needed.
#include <kernels/pair_list.hpp>

#include <stdexcept>
#include <string>

namespace talus {

struct ContactHistory {
  int capacity = 0;
  DeviceView<Vec3*> tangential_displacement;

  ContactHistory() = default;
  explicit ContactHistory(int pair_capacity)
      : capacity(pair_capacity), tangential_displacement("tangential_displacement", pair_capacity) {}

  // Room for pair_capacity pairs, the history held kept.
  void reserve_pairs(int pair_capacity) {
    capacity = pair_capacity;
    Kokkos::resize(tangential_displacement, pair_capacity);
  }
};

struct HistoryStatus {
  bool ok;
  int needed;
  int capacity;
  std::string message() const {
    return ok ? std::string("ok")
              : "contact history buffer full: " + std::to_string(needed) + " candidate pairs need a slot, capacity is " +
                    std::to_string(capacity) + "; raise the pair capacity (pairs per grain) to at least " +
                    std::to_string(needed) + " slots";
  }
};

// Carries history from (old_list, old_history) to the slots of new_list in
// new_history. The two histories must be distinct buffers.
inline HistoryStatus carry_history(const PairList& old_list, const ContactHistory& old_history,
                                   const PairList& new_list, ContactHistory& new_history) {
  if (new_list.pair_count > new_history.capacity) return {false, new_list.pair_count, new_history.capacity};
  auto old_offset = old_list.row_offset;
  auto old_second = old_list.second;
  auto old_xi = old_history.tangential_displacement;
  auto new_first = new_list.first;
  auto new_second = new_list.second;
  auto new_xi = new_history.tangential_displacement;
  const bool have_old = old_list.pair_count > 0;
  Kokkos::parallel_for(
      "talus::sphere::history::carry", Kokkos::RangePolicy<ExecSpace>(0, new_list.pair_count), KOKKOS_LAMBDA(const int k) {
        Vec3 xi{0, 0, 0};
        if (have_old) {
          const int slot = find_pair_slot(old_offset, old_second, new_first(k), new_second(k));
          if (slot >= 0) xi = old_xi(slot);
        }
        new_xi(k) = xi;
      });
  return {true, new_list.pair_count, new_history.capacity};
}

}  // namespace talus
