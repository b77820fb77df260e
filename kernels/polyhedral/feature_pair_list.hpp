#pragma once
// The feature pairs listed for the candidate grain pairs of one pair list
// (docs/polyhedral_step.md, "Listing"), with their clearances and history.
#include <kernels/config.hpp>
#include <kernels/feature_pairs.hpp>
#include <kernels/polyhedral/feature_pair_history.hpp>
#include <kernels/vec3.hpp>

#include <cstdint>

namespace talus {

// Feature pairs of the candidate grain pairs of one pair list, with their
// history. Two of these alternate: a relisting fills the other from this one.
struct FeaturePairList {
  int capacity = 0;
  int count = 0;
  DeviceView<int*> offset;                // pair capacity + 1
  DeviceView<FeaturePairId*> id;          // capacity
  DeviceView<int*> pair_of;               // capacity: the candidate grain pair (pair list slot) of each entry
  DeviceView<Real*> clearance;            // capacity: skip while P_i + P_j < clearance (clearance.hpp)
  DeviceView<Real*> pair_clearance;       // pair capacity: skip the whole grain pair while P_i + P_j < it
  DeviceView<std::uint8_t*> touching;     // capacity (friction only): touched at the last step
  FeaturePairHistory springs;             // per grain pair (friction only): the touching entries' springs

  FeaturePairList() = default;
  FeaturePairList(int pair_capacity, int feature_capacity, bool with_history, int springs_per_pair)
      : capacity(feature_capacity), offset("feature_pair_offset", pair_capacity + 1), id("feature_pair_id", feature_capacity),
        pair_of("feature_pair_grain_pair", feature_capacity), clearance("feature_pair_clearance", feature_capacity),
        pair_clearance("feature_pair_pair_clearance", pair_capacity) {
    if (with_history) {
      touching = DeviceView<std::uint8_t*>("feature_pair_touching", feature_capacity);
      springs = FeaturePairHistory(pair_capacity, springs_per_pair);
    }
  }

  // Room for pair_capacity candidate grain pairs, the offsets, pair
  // clearances and springs held kept.
  void reserve_pairs(int pair_capacity) {
    Kokkos::resize(offset, pair_capacity + 1);
    Kokkos::resize(pair_clearance, pair_capacity);
    if (springs.allocated()) springs.reserve(pair_capacity, springs.records);
  }

  // Room for feature_capacity entries; the entries held are lost (a
  // relisting fills the list afresh). Offsets and pair clearances are kept.
  void reserve_entries(int feature_capacity) {
    capacity = feature_capacity;
    count = 0;
    Kokkos::realloc(id, feature_capacity);
    Kokkos::realloc(pair_of, feature_capacity);
    Kokkos::realloc(clearance, feature_capacity);
    if (touching.data() != nullptr) Kokkos::realloc(touching, feature_capacity);
  }
};

}  // namespace talus
