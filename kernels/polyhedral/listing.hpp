#pragma once
// Listing the feature pairs of every candidate grain pair, in three passes
// (count, scan, fill) in the fixed listing order of feature_pairs.hpp, and
// carrying the history of the previous list by key (grain pair, feature pair
// id) (docs/polyhedral_step.md, "Listing"). The count and fill walk a grain
// pair with one thread (CPUs) or with a team whose lanes take the walk's
// units (GPUs: a grain pair's walk is ~150 units of very unequal cost); the
// team's fill places each unit's entries by a scan over the units, so both
// forms write the same list in the same order.
#include <kernels/feature_pairs.hpp>
#include <kernels/pair_list.hpp>
#include <kernels/polyhedral/clearance.hpp>
#include <kernels/polyhedral/setup.hpp>
#include <kernels/polyhedral/feature_pair_list.hpp>
#include <kernels/polyhedral/world_frame.hpp>

namespace talus::polyhedral {

using ListingTeam = Kokkos::TeamPolicy<ExecSpace>::member_type;

// Grain pair k's poses and its listing walk: where a team's count or fill starts.
struct GrainPairWalk {
  GrainPose gi, gj;
  FeaturePairWalk walk;
};

KOKKOS_INLINE_FUNCTION GrainPairWalk grain_pair_walk(const GrainState& s, const ShapeTable& t,
                                                     const WorldFrameCache& c, const int i, const int j,
                                                     const Vec3& shift_j, const Real margin) {
  GrainPairWalk p{cached_pose(s, t, c, i), cached_pose(s, t, c, j, shift_j), {}};
  p.walk = feature_pair_walk(t, p.gi, p.gj, margin);
  return p;
}

// Feature pairs listed by unit u of a grain pair's walk.
KOKKOS_INLINE_FUNCTION int unit_listed(const ShapeTable& t, const GrainPairWalk& p, const int u) {
  FeaturePairCounter counter;
  walk_feature_pair_unit(t, p.gi, p.gj, p.walk, u, counter);
  return counter.listed;
}

// Count pass: feature pairs of every candidate grain pair.
inline void count_feature_pairs_per_pair(const GrainState& s, const ShapeTable& t, const WorldFrameCache& c,
                                         const PairList& list, Real margin, const DeviceView<int*>& counts,
                                         const GrainPairParallelism parallelism) {
  auto first = list.first;
  auto second = list.second;
  const PairShift shift = list.shift;
  const GrainState st = s;
  const ShapeTable table = t;
  const WorldFrameCache cache = c;
  if (parallelism == GrainPairParallelism::ThreadPerPair) {
    Kokkos::parallel_for(
        "talus::polyhedral::listing::count", Kokkos::RangePolicy<ExecSpace>(0, list.pair_count),
        KOKKOS_LAMBDA(const int k) {
          counts(k) = count_feature_pairs(table, cached_pose(st, table, cache, first(k)),
                                          cached_pose(st, table, cache, second(k), shift(k)), margin)
                          .listed;
        });
    return;
  }
  Kokkos::parallel_for(
      "talus::polyhedral::listing::count_team", Kokkos::TeamPolicy<ExecSpace>(list.pair_count, grain_pair_lanes()),
      KOKKOS_LAMBDA(const ListingTeam& team) {
        const int k = team.league_rank();
        const GrainPairWalk pair = grain_pair_walk(st, table, cache, first(k), second(k), shift(k), margin);
        int listed = 0;
        Kokkos::parallel_reduce(
            Kokkos::TeamThreadRange(team, pair.walk.units()),
            [&](const int u, int& n) { n += unit_listed(table, pair, u); }, listed);
        Kokkos::single(Kokkos::PerTeam(team), [&]() { counts(k) = listed; });
      });
}

// Fill visitor: id, grain pair and clearance at the listing (P = 0) of each
// entry.
struct FeaturePairListWriter {
  DeviceView<FeaturePairId*> ids;
  DeviceView<int*> pair_of;
  DeviceView<Real*> clearance;
  int pair;
  Real reach;  // skip_reach of the pair
  int next;
  KOKKOS_INLINE_FUNCTION void exact_test() {}
  KOKKOS_INLINE_FUNCTION void operator()(FeaturePairId id, const FeaturePairGeometry& g) {
    ids(next) = id;
    pair_of(next) = pair;
    clearance(next) = g.separation - reach;
    ++next;
  }
};

// Fill pass, in the listing order of feature_pairs.hpp (ids ascending).
inline void fill_feature_pairs_per_pair(const GrainState& s, const ShapeTable& t, const WorldFrameCache& c,
                                        const PairList& list, Real margin, const FeaturePairList& out,
                                        const GrainPairParallelism parallelism) {
  auto first = list.first;
  auto second = list.second;
  const PairShift shift = list.shift;
  auto offset = out.offset;
  auto ids = out.id;
  auto pair_of = out.pair_of;
  auto clearance = out.clearance;
  const GrainState st = s;
  const ShapeTable table = t;
  const WorldFrameCache cache = c;
  if (parallelism == GrainPairParallelism::ThreadPerPair) {
    Kokkos::parallel_for(
        "talus::polyhedral::listing::fill", Kokkos::RangePolicy<ExecSpace>(0, list.pair_count),
        KOKKOS_LAMBDA(const int k) {
          const Real reach = skip_reach(table, st.shape_id(first(k)), st.shape_id(second(k)));
          FeaturePairListWriter writer{ids, pair_of, clearance, k, reach, offset(k)};
          for_each_feature_pair(table, cached_pose(st, table, cache, first(k)),
                                cached_pose(st, table, cache, second(k), shift(k)), margin, writer);
        });
    return;
  }
  // A scan over the units: each unit's entries start after those of the
  // units before it (counted in the scan's first call, written in its final one).
  Kokkos::parallel_for(
      "talus::polyhedral::listing::fill_team", Kokkos::TeamPolicy<ExecSpace>(list.pair_count, grain_pair_lanes()),
      KOKKOS_LAMBDA(const ListingTeam& team) {
        const int k = team.league_rank();
        const GrainPairWalk pair = grain_pair_walk(st, table, cache, first(k), second(k), shift(k), margin);
        const Real reach = skip_reach(table, pair.gi.shape, pair.gj.shape);
        const int begin = offset(k);
        Kokkos::parallel_scan(Kokkos::TeamThreadRange(team, pair.walk.units()),
                              [&](const int u, int& slot, const bool final) {
                                if (!final) {
                                  slot += unit_listed(table, pair, u);
                                  return;
                                }
                                FeaturePairListWriter writer{ids, pair_of, clearance, k, reach, begin + slot};
                                walk_feature_pair_unit(table, pair.gi, pair.gj, pair.walk, u, writer);
                                slot = writer.next - begin;
                              });
      });
}

// History of every new feature pair from the old list: same grain pair (i, j)
// (rows of both pair lists sorted by second grain) and same feature pair id
// (ids ascending within a grain pair); none where there is none. A new grain
// pair's block gets the springs of its entries that touched, in its entries'
// order; the rest of the block is free.
inline void carry_feature_history(const PairList& old_pairs, const FeaturePairList& old_features,
                                  const PairList& new_pairs, const FeaturePairList& new_features) {
  auto old_row = old_pairs.row_offset;
  auto old_second = old_pairs.second;
  auto old_offset = old_features.offset;
  auto old_id = old_features.id;
  auto old_touching = old_features.touching;
  const FeaturePairHistory old_springs = old_features.springs;
  auto new_first = new_pairs.first;
  auto new_second = new_pairs.second;
  auto new_offset = new_features.offset;
  auto new_id = new_features.id;
  auto new_touching = new_features.touching;
  const FeaturePairHistory new_springs = new_features.springs;
  const bool have_old = old_pairs.pair_count > 0 && old_features.count > 0;
  Kokkos::parallel_for(
      "talus::polyhedral::listing::carry_history", Kokkos::RangePolicy<ExecSpace>(0, new_pairs.pair_count),
      KOKKOS_LAMBDA(const int k) {
        int old_begin = 0, old_end = 0, slot = -1;
        if (have_old) {
          slot = find_pair_slot(old_row, old_second, new_first(k), new_second(k));
          if (slot >= 0) {
            old_begin = old_offset(slot);
            old_end = old_offset(slot + 1);
          }
        }
        int r = 0;
        for (int m = new_offset(k); m < new_offset(k + 1); ++m) {
          const FeaturePairId id = new_id(m);
          const int o = lower_bound(old_id, old_begin, old_end, id);
          const bool touched = o < old_end && old_id(o) == id && old_touching(o);
          new_touching(m) = touched ? 1 : 0;
          if (!touched) continue;
          const int from = old_springs.find(slot, id);
          new_springs.id(k, r) = id;
          new_springs.xi(k, r) = old_springs.xi(slot, from);
          new_springs.last_point(k, r) = old_springs.last_point(slot, from);
          ++r;
        }
        for (; r < new_springs.records; ++r) new_springs.id(k, r) = kFreeRecord;
      });
}

}  // namespace talus::polyhedral
