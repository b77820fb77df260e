#pragma once
// The tangential springs of the touching feature pairs (docs/polyhedral_step.md,
// "History"): a few records per candidate grain pair, each the feature pair's
// id, its spring xi and its contact point at the last step, instead of those
// for every listed entry (of the ~1 000 entries a Voronoi grain lists, a
// handful touch). The thread that evaluates a grain pair owns its records, so
// no atomics are needed; where a record sits in its grain pair's block never
// enters the arithmetic.
//
// Invariant: an entry of the list has a record in its grain pair's block
// exactly when its touching flag is set (FeaturePairList::touching), and a
// free record holds kFreeRecord.
#include <kernels/config.hpp>
#include <kernels/feature_pairs.hpp>
#include <kernels/vec3.hpp>

namespace talus {

inline constexpr FeaturePairId kFreeRecord = ~FeaturePairId(0);

struct FeaturePairHistory {
  int records = 0;                   // records per candidate grain pair
  DeviceView<FeaturePairId**> id;    // [grain pair][record]: the entry's id, or kFreeRecord
  DeviceView<Vec3**> xi;             // [grain pair][record]: tangential spring
  DeviceView<Vec3**> last_point;     // [grain pair][record]: contact point at the last step

  FeaturePairHistory() = default;
  FeaturePairHistory(int pair_capacity, int records_per_pair)
      : records(records_per_pair), id("feature_spring_id", pair_capacity, records_per_pair),
        xi("feature_spring_xi", pair_capacity, records_per_pair),
        last_point("feature_spring_last_point", pair_capacity, records_per_pair) {
    free_beyond(0, 0);
  }

  bool allocated() const { return id.data() != nullptr; }

  // Records a block grows to when a grain pair needs `needed`: a quarter
  // more, so that growth is rare.
  static int grown(const int needed) { return needed + (needed + 3) / 4; }

  // Record of feature pair `f` in grain pair k's block, or -1.
  KOKKOS_INLINE_FUNCTION int find(const int k, const FeaturePairId f) const {
    for (int r = 0; r < records; ++r)
      if (id(k, r) == f) return r;
    return -1;
  }

  // A free record of grain pair k's block, taken for `f` (with a zero spring),
  // or -1 where the block is full (the caller checked it is not).
  KOKKOS_INLINE_FUNCTION int take(const int k, const FeaturePairId f) const {
    for (int r = 0; r < records; ++r)
      if (id(k, r) == kFreeRecord) {
        id(k, r) = f;
        xi(k, r) = Vec3{0, 0, 0};
        return r;
      }
    return -1;
  }

  // Room for pair_capacity grain pairs of records_per_pair records each, the
  // records held kept (a grain pair's block keeps its records in place).
  void reserve(int pair_capacity, int records_per_pair) {
    const int old_pairs = static_cast<int>(id.extent(0)), old_records = records;
    Kokkos::resize(id, pair_capacity, records_per_pair);
    Kokkos::resize(xi, pair_capacity, records_per_pair);
    Kokkos::resize(last_point, pair_capacity, records_per_pair);
    records = records_per_pair;
    free_beyond(old_pairs, old_records);  // Kokkos::resize leaves what it adds uninitialised
  }

  // Frees every record outside the first `pairs` grain pairs' first `kept`
  // records (public: a device lambda's enclosing function may not be private).
  void free_beyond(const int pairs, const int kept) const {
    const auto ids = id;
    Kokkos::parallel_for(
        "talus::polyhedral::history::free_added",
        Kokkos::MDRangePolicy<ExecSpace, Kokkos::Rank<2>>({0, 0}, {static_cast<int>(id.extent(0)), records}),
        KOKKOS_LAMBDA(const int k, const int r) {
          if (k >= pairs || r >= kept) ids(k, r) = kFreeRecord;
        });
  }
};

}  // namespace talus
