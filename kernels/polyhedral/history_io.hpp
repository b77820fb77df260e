#pragma once
// Checkpoints of the polyhedral contact history (kernels/engine_state.hpp):
// every listed feature pair that carries history (xi with any bit set, or
// touching at the last step), keyed by (i, j, FeaturePairId) in list order,
// with xi, its touching flag and its last contact point; the wall history
// [vertex slot][wall] and the wall touching counts [grain][wall] whole. The
// import looks every slot of the list relisted at the imported poses up in
// the keys; a key not listed there is an error (the listings differ). (The
// last point of a pair that did not touch is never read: the hand-over reads
// it for stopping pairs only.)
#include <kernels/engine_state.hpp>
#include <kernels/pair_list.hpp>
#include <kernels/polyhedral/clearance.hpp>
#include <kernels/polyhedral/feature_pair_list.hpp>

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

inline void export_feature_history(const PairList& list, const FeaturePairList& fp, EngineState& out) {
  const std::vector<std::int64_t> listed = listed_keys(list, fp);
  auto xi = state_io::host_prefix(fp.xi, fp.count);
  auto touching = state_io::host_prefix(fp.touching, fp.count);
  auto point = state_io::host_prefix(fp.last_point, fp.count);
  std::vector<std::int64_t> keys, flags;
  std::vector<double> xis, points;
  for (int m = 0; m < fp.count; ++m) {
    if (!touching(m) && !state_io::any_bit(xi(m))) continue;
    keys.insert(keys.end(), listed.begin() + 3 * m, listed.begin() + 3 * m + 3);
    flags.push_back(touching(m));
    state_io::put(xis, xi(m));
    state_io::put(points, point(m));
  }
  out.integers["contacts.feature_key"] = keys;
  out.integers["contacts.feature_touching"] = flags;
  out.reals["contacts.feature_xi"] = xis;
  out.reals["contacts.feature_last_point"] = points;
}

// Into the feature pairs `fp` of `list`, relisted at the imported poses; the
// pair clearances follow the imported touching flags.
inline void import_feature_history(const PairList& list, const FeaturePairList& fp, const EngineState& in) {
  const std::vector<std::int64_t>& keys = in.integer_block("contacts.feature_key");
  const state_io::SortedKeys sorted(keys, 3, "contacts.feature_key");
  const std::vector<std::int64_t>& flags = in.integer_block("contacts.feature_touching");
  const std::vector<double>& xis = in.real_block("contacts.feature_xi");
  const std::vector<double>& points = in.real_block("contacts.feature_last_point");
  if (flags.size() != sorted.size())
    throw std::runtime_error("engine state block 'contacts.feature_touching' does not match the keys");
  state_io::check_size(xis, 3 * sorted.size(), "contacts.feature_xi");
  state_io::check_size(points, 3 * sorted.size(), "contacts.feature_last_point");
  const std::vector<std::int64_t> listed = listed_keys(list, fp);
  auto xi = Kokkos::create_mirror_view(fp.xi);
  auto touching = Kokkos::create_mirror_view(fp.touching);
  auto point = Kokkos::create_mirror_view(fp.last_point);
  for (int m = 0; m < static_cast<int>(xi.extent(0)); ++m) {
    xi(m) = Vec3{0, 0, 0};
    touching(m) = 0;
    point(m) = Vec3{0, 0, 0};
  }
  std::size_t found = 0;
  for (int m = 0; m < fp.count; ++m) {
    const long at = sorted.find(listed.data() + 3 * m);
    if (at < 0) continue;
    const std::size_t a = static_cast<std::size_t>(at);
    xi(m) = state_io::vec3_at(xis, a);
    touching(m) = static_cast<std::uint8_t>(flags[a] != 0);
    point(m) = state_io::vec3_at(points, a);
    ++found;
  }
  if (found != sorted.size())
    throw std::runtime_error("engine state: " + std::to_string(sorted.size() - found) + " of " +
                             std::to_string(sorted.size()) +
                             " feature pair springs of the state are not listed at its poses");
  Kokkos::deep_copy(fp.xi, xi);
  Kokkos::deep_copy(fp.touching, touching);
  Kokkos::deep_copy(fp.last_point, point);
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
