#pragma once
// Candidate pairs (i < j) whose bounding spheres are closer than the skin, in
// compressed rows by first grain; each row sorted by second grain. A second
// index, by second grain, lists the pairs in which a grain is the second one
// (in increasing pair order), so a per-grain gather visits every pair of a
// grain in a fixed order without atomics.
//
// Validity: built at positions x0 with cutoff r_i + r_j + skin, the list holds
// every touching pair as long as no grain has moved more than skin / 2 from
// x0 (the gap of a pair closes by at most the sum of the two displacements).
//
// Periodic axes (periodic_box.hpp): the 27-cell stencil wraps around them and
// each pair carries the image of its second grain that it meets (PairShift's
// base, sorted with the second grain).
#include <kernels/binning.hpp>
#include <kernels/periodic_box.hpp>

namespace talus {

struct PairList {
  int grain_count = 0;
  int pair_count = 0;
  int capacity = 0;
  DeviceView<int*> row_offset;        // grain_count + 1: pairs of grain i as first
  DeviceView<int*> first;             // capacity
  DeviceView<int*> second;            // capacity
  DeviceView<int*> as_second_offset;  // grain_count + 1
  DeviceView<int*> as_second_pair;    // capacity: pair indices, ascending
  DeviceView<int*> row_count;         // grain_count + 1 (scratch)
  DeviceView<Vec3*> reference_position;  // positions the list was built at
  PairShift shift;  // base: capacity with periodic axes, else no rows (every shift 0)

  PairList() = default;
  // image: the grains' periods removed (periodic axes only, else unused).
  PairList(int grains, int pair_capacity, const PeriodicBox& box = PeriodicBox{},
           const DeviceView<Vec3*>& image = DeviceView<Vec3*>())
      : grain_count(grains),
        capacity(pair_capacity),
        row_offset("pair_row_offset", grains + 1),
        first("pair_first", pair_capacity),
        second("pair_second", pair_capacity),
        as_second_offset("pair_as_second_offset", grains + 1),
        as_second_pair("pair_as_second", pair_capacity),
        row_count("pair_row_count", grains + 1),
        reference_position("pair_reference_position", grains),
        shift{DeviceView<Vec3*>("pair_image_base", box.any() ? pair_capacity : 0), first, second, image, box} {}

  // Room for pair_capacity pairs, the pairs held kept (a list that must
  // outlive the growth: the old list a rebuild carries history from).
  void reserve_pairs(int pair_capacity) {
    capacity = pair_capacity;
    Kokkos::resize(first, pair_capacity);
    Kokkos::resize(second, pair_capacity);
    Kokkos::resize(as_second_pair, pair_capacity);
    if (shift.base.extent(0) > 0) Kokkos::resize(shift.base, pair_capacity);
    shift.first = first;
    shift.second = second;
  }
};

namespace detail {
// Calls visit(j, m) for every grain j > i of the 27 cells around grain i
// whose bounding sphere, at its image x_j + m L, is within skin of grain
// i's, in a fixed order; m is integer valued, 0 but along periodic axes,
// where the neighbour cells wrap around (the grid has >= 3 cells there, so
// the three are distinct).
template <class Visit>
KOKKOS_INLINE_FUNCTION void for_each_candidate(const int i, const GridSpec& g, const PeriodicBox& box,
                                               const DeviceView<int*>& cell_start,
                                               const DeviceView<int*>& sorted_grain,
                                               const DeviceView<Vec3*>& position, const DeviceView<Real*>& radius,
                                               const Real skin, Visit&& visit) {
  const Vec3 pi = position(i);
  const Real ri = radius(i);
  const int c[3] = {GridSpec::axis_cell(pi.x, g.lo.x, g.cell_size.x, g.nx),
                    GridSpec::axis_cell(pi.y, g.lo.y, g.cell_size.y, g.ny),
                    GridSpec::axis_cell(pi.z, g.lo.z, g.cell_size.z, g.nz)};
  const int n[3] = {g.nx, g.ny, g.nz};
  int from[3], to[3];
  for (int a = 0; a < 3; ++a) {
    from[a] = box.periodic[a] ? c[a] - 1 : (c[a] > 0 ? c[a] - 1 : 0);
    to[a] = box.periodic[a] ? c[a] + 1 : (c[a] + 1 < n[a] ? c[a] + 1 : c[a]);
  }
  // The cell of coordinate u along axis a, and the period m crossed to it.
  auto wrapped = [&](const int a, const int u, Real& m) {
    m = 0;
    if (u < 0) {
      m = -1;
      return u + n[a];
    }
    if (u >= n[a]) {
      m = 1;
      return u - n[a];
    }
    return u;
  };
  for (int z = from[2]; z <= to[2]; ++z)
    for (int y = from[1]; y <= to[1]; ++y)
      for (int x = from[0]; x <= to[0]; ++x) {
        Vec3 m{0, 0, 0};
        const int cell = g.cell_index(wrapped(0, x, m.x), wrapped(1, y, m.y), wrapped(2, z, m.z));
        const Vec3 shift = periods_length(box, m);
        for (int k = cell_start(cell); k < cell_start(cell + 1); ++k) {
          const int j = sorted_grain(k);
          if (j <= i) continue;
          const Real cutoff = ri + radius(j) + skin;
          if (norm2(shifted(position(j), shift) - pi) < cutoff * cutoff) visit(j, m);
        }
      }
}

// Insertion sort of a short run of ints.
KOKKOS_INLINE_FUNCTION void sort_run(const DeviceView<int*>& v, const int begin, const int end) {
  for (int a = begin + 1; a < end; ++a) {
    const int key = v(a);
    int b = a - 1;
    while (b >= begin && v(b) > key) {
      v(b + 1) = v(b);
      --b;
    }
    v(b + 1) = key;
  }
}

// The same sort of a run of second grains, moving each pair's image base
// (where there are images) with it.
KOKKOS_INLINE_FUNCTION void sort_run(const DeviceView<int*>& v, const DeviceView<Vec3*>& base, const int begin,
                                     const int end) {
  if (base.extent(0) == 0) return sort_run(v, begin, end);
  for (int a = begin + 1; a < end; ++a) {
    const int key = v(a);
    const Vec3 key_base = base(a);
    int b = a - 1;
    while (b >= begin && v(b) > key) {
      v(b + 1) = v(b);
      base(b + 1) = base(b);
      --b;
    }
    v(b + 1) = key;
    base(b + 1) = key_base;
  }
}

// Exclusive scan of counts[0..n) into offsets[0..n]; returns the total.
inline int exclusive_scan(const DeviceView<int*>& counts, const DeviceView<int*>& offsets, const int n) {
  Kokkos::parallel_scan(
      "talus::pair_list::scan", Kokkos::RangePolicy<ExecSpace>(0, n + 1),
      KOKKOS_LAMBDA(const int i, int& running, const bool final) {
        const int here = i < n ? counts(i) : 0;
        if (final) offsets(i) = running;
        running += here;
      });
  int total = 0;
  Kokkos::deep_copy(total, Kokkos::subview(offsets, n));
  return total;
}
}  // namespace detail

// First index in [lo, hi) of sorted v whose value is >= key.
template <class View, class Key>
KOKKOS_INLINE_FUNCTION int lower_bound(const View& v, int lo, int hi, const Key& key) {
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (v(mid) < key)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

// The slot of grain pair (i, j), i < j, in a list given by its row offsets
// and second grains (rows sorted by second grain), or -1 if it is not listed.
KOKKOS_INLINE_FUNCTION int find_pair_slot(const DeviceView<int*>& row_offset, const DeviceView<int*>& second,
                                          const int i, const int j) {
  const int row_end = row_offset(i + 1);
  const int slot = lower_bound(second, row_offset(i), row_end, j);
  return slot < row_end && second(slot) == j ? slot : -1;
}

// Builds the candidate pairs at the current positions from freshly binned
// grains. Returns the number of pairs found; when it exceeds list.capacity the
// list is left without pairs (pair_count = 0) and the caller must report the
// overflow (nothing is truncated silently).
inline int build_pair_list(const CellBins& bins, const DeviceView<Vec3*>& position,
                           const DeviceView<Real*>& radius, const Real skin, PairList& list) {
  const int n = list.grain_count;
  const GridSpec g = bins.grid;
  const PeriodicBox box = list.shift.box;
  auto cell_start = bins.cell_start;
  auto sorted_grain = bins.sorted_grain;
  auto row_count = list.row_count;
  auto row_offset = list.row_offset;
  using Policy = Kokkos::RangePolicy<ExecSpace>;

  Kokkos::parallel_for(
      "talus::pair_list::count", Policy(0, n), KOKKOS_LAMBDA(const int i) {
        int count = 0;
        detail::for_each_candidate(i, g, box, cell_start, sorted_grain, position, radius, skin,
                                   [&](const int, const Vec3&) { ++count; });
        row_count(i) = count;
      });
  const int total = detail::exclusive_scan(row_count, row_offset, n);
  list.pair_count = 0;
  if (total > list.capacity) return total;

  auto first = list.first;
  auto second = list.second;
  auto base = list.shift.base;
  auto image = list.shift.image;
  Kokkos::parallel_for(
      "talus::pair_list::fill", Policy(0, n), KOKKOS_LAMBDA(const int i) {
        int k = row_offset(i);
        detail::for_each_candidate(i, g, box, cell_start, sorted_grain, position, radius, skin,
                                   [&](const int j, const Vec3& m) {
                                     first(k) = i;
                                     second(k) = j;
                                     if (base.extent(0) > 0) {  // c = m + n_i - n_j (periodic_box.hpp)
                                       const Vec3 ni = image(i), nj = image(j);
                                       base(k) = Vec3{m.x + ni.x - nj.x, m.y + ni.y - nj.y, m.z + ni.z - nj.z};
                                     }
                                     ++k;
                                   });
        detail::sort_run(second, base, row_offset(i), row_offset(i + 1));
      });

  // Index by second grain: count, scan, place (integer atomics hand out
  // slots), then sort each run by pair index so the order is fixed.
  auto as_second_offset = list.as_second_offset;
  auto as_second_pair = list.as_second_pair;
  Kokkos::deep_copy(row_count, 0);
  Kokkos::parallel_for(
      "talus::pair_list::count_second", Policy(0, total),
      KOKKOS_LAMBDA(const int k) { Kokkos::atomic_fetch_add(&row_count(second(k)), 1); });
  detail::exclusive_scan(row_count, as_second_offset, n);
  Kokkos::deep_copy(row_count, 0);
  Kokkos::parallel_for(
      "talus::pair_list::place_second", Policy(0, total), KOKKOS_LAMBDA(const int k) {
        const int j = second(k);
        as_second_pair(as_second_offset(j) + Kokkos::atomic_fetch_add(&row_count(j), 1)) = k;
      });
  Kokkos::parallel_for(
      "talus::pair_list::sort_second", Policy(0, n),
      KOKKOS_LAMBDA(const int j) { detail::sort_run(as_second_pair, as_second_offset(j), as_second_offset(j + 1)); });

  Kokkos::deep_copy(list.reference_position, position);
  list.pair_count = total;
  return total;
}

// Largest squared displacement of any grain since the list was built.
inline Real max_displacement_squared(const DeviceView<Vec3*>& position, const PairList& list) {
  auto reference = list.reference_position;
  Real result = 0;
  Kokkos::parallel_reduce(
      "talus::pair_list::max_displacement", Kokkos::RangePolicy<ExecSpace>(0, list.grain_count),
      KOKKOS_LAMBDA(const int i, Real& m) {
        const Real d2 = norm2(position(i) - reference(i));
        if (d2 > m) m = d2;
      },
      Kokkos::Max<Real>(result));
  return result;
}

}  // namespace talus
