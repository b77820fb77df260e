#pragma once
// Checkpoints of the polyhedral contact history (kernels/engine_state.hpp):
// every listed feature pair that touched at the last step (the entries with
// a spring record, feature_pair_history.hpp), keyed by (i, j, FeaturePairId)
// in list order, with xi, its touching flag (1) and its last contact point;
// the wall history [vertex slot][wall] and the wall touching counts
// [grain][wall] whole. The import looks every slot of the list relisted at
// the imported poses up in the keys; a key not listed there is an error (the
// listings differ), and so is a key that did not touch (no talus writes one:
// an entry that stops touching forgets its spring).
#include <kernels/engine_state.hpp>
#include <kernels/pair_list.hpp>
#include <kernels/polyhedral/clearance.hpp>
#include <kernels/polyhedral/feature_pair_list.hpp>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus::polyhedral {

// Host copy of the key (i, j, FeaturePairId) of every listed feature pair of
// `list`, three integers per entry, in list order.
inline std::vector<std::int64_t> listed_keys(const PairList& list, const FeaturePairList& fp) {
  const int np = list.pair_count;
  auto first = state_io::host_prefix(list.first, np);
  auto second = state_io::host_prefix(list.second, np);
  auto offset = state_io::host_prefix(fp.offset, np + 1);
  auto id = state_io::host_prefix(fp.id, fp.count);
  std::vector<std::int64_t> keys;
  keys.reserve(3 * static_cast<std::size_t>(fp.count));
  for (int k = 0; k < np; ++k)
    for (int m = offset(k); m < offset(k + 1); ++m)
      keys.insert(keys.end(), {first(k), second(k), static_cast<std::int64_t>(id(m))});
  return keys;
}

// Host copies of a list's spring blocks.
struct HostSprings {
  typename DeviceView<FeaturePairId**>::HostMirror id;
  typename DeviceView<Vec3**>::HostMirror xi, last_point;
  int find(int k, FeaturePairId f) const {
    for (int r = 0; r < static_cast<int>(id.extent(1)); ++r)
      if (id(k, r) == f) return r;
    return -1;
  }
};

inline HostSprings host_springs(const FeaturePairHistory& h) {
  return {Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), h.id),
          Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), h.xi),
          Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), h.last_point)};
}

inline void export_feature_history(const PairList& list, const FeaturePairList& fp, EngineState& out) {
  const std::vector<std::int64_t> listed = listed_keys(list, fp);
  auto touching = state_io::host_prefix(fp.touching, fp.count);
  auto pair_of = state_io::host_prefix(fp.pair_of, fp.count);
  const HostSprings springs = host_springs(fp.springs);
  std::vector<std::int64_t> keys, flags;
  std::vector<double> xis, points;
  for (int m = 0; m < fp.count; ++m) {
    if (!touching(m)) continue;
    const int k = pair_of(m);
    const int r = springs.find(k, static_cast<FeaturePairId>(listed[3 * m + 2]));
    if (r < 0) throw std::logic_error("export_feature_history: a touching feature pair has no spring record");
    keys.insert(keys.end(), listed.begin() + 3 * m, listed.begin() + 3 * m + 3);
    flags.push_back(1);
    state_io::put(xis, springs.xi(k, r));
    state_io::put(points, springs.last_point(k, r));
  }
  out.integers["contacts.feature_key"] = keys;
  out.integers["contacts.feature_touching"] = flags;
  out.reals["contacts.feature_xi"] = xis;
  out.reals["contacts.feature_last_point"] = points;
}

// Into the feature pairs `fp` of `list`, relisted at the imported poses; the
// pair clearances follow the imported touching flags.
inline void import_feature_history(const PairList& list, FeaturePairList& fp, const EngineState& in) {
  const std::vector<std::int64_t>& keys = in.integer_block("contacts.feature_key");
  const state_io::SortedKeys sorted(keys, 3, "contacts.feature_key");
  const std::vector<std::int64_t>& flags = in.integer_block("contacts.feature_touching");
  const std::vector<double>& xis = in.real_block("contacts.feature_xi");
  const std::vector<double>& points = in.real_block("contacts.feature_last_point");
  if (flags.size() != sorted.size())
    throw std::runtime_error("engine state block 'contacts.feature_touching' does not match the keys");
  state_io::check_size(xis, 3 * sorted.size(), "contacts.feature_xi");
  state_io::check_size(points, 3 * sorted.size(), "contacts.feature_last_point");
  for (const std::int64_t f : flags)
    if (f == 0)
      throw std::runtime_error("engine state block 'contacts.feature_touching': a feature pair spring that did not "
                               "touch at the last step (this talus keeps springs of touching pairs only)");
  const std::vector<std::int64_t> listed = listed_keys(list, fp);
  auto pair_of = state_io::host_prefix(fp.pair_of, fp.count);
  auto touching = Kokkos::create_mirror_view(fp.touching);
  for (int m = 0; m < static_cast<int>(touching.extent(0)); ++m) touching(m) = 0;
  // The records each grain pair needs, for room before they are written.
  std::vector<int> at(static_cast<std::size_t>(list.pair_count), 0);
  std::vector<long> key_of(static_cast<std::size_t>(fp.count), -1);
  int most = 0;
  std::size_t found = 0;
  for (int m = 0; m < fp.count; ++m) {
    const long a = sorted.find(listed.data() + 3 * m);
    if (a < 0) continue;
    key_of[static_cast<std::size_t>(m)] = a;
    most = std::max(most, ++at[static_cast<std::size_t>(pair_of(m))]);
    ++found;
  }
  if (found != sorted.size())
    throw std::runtime_error("engine state: " + std::to_string(sorted.size() - found) + " of " +
                             std::to_string(sorted.size()) +
                             " feature pair springs of the state are not listed at its poses");
  FeaturePairHistory& springs = fp.springs;
  if (most > springs.records) springs.reserve(static_cast<int>(springs.id.extent(0)), FeaturePairHistory::grown(most));
  auto id = Kokkos::create_mirror_view(springs.id);
  auto xi = Kokkos::create_mirror_view(springs.xi);
  auto point = Kokkos::create_mirror_view(springs.last_point);
  for (std::size_t k = 0; k < id.extent(0); ++k)
    for (std::size_t r = 0; r < id.extent(1); ++r) id(k, r) = kFreeRecord;
  std::fill(at.begin(), at.end(), 0);
  for (int m = 0; m < fp.count; ++m) {
    const long a = key_of[static_cast<std::size_t>(m)];
    if (a < 0) continue;
    const int k = pair_of(m), r = at[static_cast<std::size_t>(k)]++;
    id(k, r) = static_cast<FeaturePairId>(listed[3 * static_cast<std::size_t>(m) + 2]);
    xi(k, r) = state_io::vec3_at(xis, static_cast<std::size_t>(a));
    point(k, r) = state_io::vec3_at(points, static_cast<std::size_t>(a));
    touching(m) = 1;
  }
  Kokkos::deep_copy(springs.id, id);
  Kokkos::deep_copy(springs.xi, xi);
  Kokkos::deep_copy(springs.last_point, point);
  Kokkos::deep_copy(fp.touching, touching);
  set_pair_clearance(list, fp, true);
}

inline void export_wall_history(const DeviceView<Vec3**>& history, const DeviceView<int**>& touching,
                                EngineState& out) {
  out.reals["contacts.wall_history"] = state_io::export_vec3_table(history);
  auto wt = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), touching);
  std::vector<std::int64_t> counts;
  for (std::size_t a = 0; a < wt.extent(0); ++a)
    for (std::size_t b = 0; b < wt.extent(1); ++b) counts.push_back(wt(a, b));
  out.integers["contacts.wall_touching"] = counts;
}

inline void import_wall_history(const DeviceView<Vec3**>& history, const DeviceView<int**>& touching,
                                const EngineState& in) {
  state_io::import_vec3_table(history, in.real_block("contacts.wall_history"), "contacts.wall_history");
  const std::vector<std::int64_t>& counts = in.integer_block("contacts.wall_touching");
  auto wt = Kokkos::create_mirror_view(touching);
  if (counts.size() != wt.extent(0) * wt.extent(1))
    throw std::runtime_error("engine state block 'contacts.wall_touching' does not match this scene");
  std::size_t c = 0;
  for (std::size_t a = 0; a < wt.extent(0); ++a)
    for (std::size_t b = 0; b < wt.extent(1); ++b) wt(a, b) = static_cast<int>(counts[c++]);
  Kokkos::deep_copy(touching, wt);
}

}  // namespace talus::polyhedral
