#pragma once
// Uniform cell grid over the scene's domain and a stable counting sort of the
// grains by cell. Stable means: inside a cell, grains are in increasing index
// order, whatever order the threads ran in (an integer atomic hands out slots,
// then each cell is sorted by grain index), so every list built from the grid
// is the same on every run.
//
// Coverage: every grain must lie inside the domain. A grain outside is never
// clamped into a border cell (it would silently miss its contacts): binning
// reports it to the host, which raises an error naming it.
#include <kernels/vec3.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace talus {

// A grain outside the domain at a rebuild (the host's error; the run's
// watchdog reports it as an instability, io/watchdog.hpp).
class GrainLeftDomain : public std::runtime_error {
 public:
  GrainLeftDomain(const std::string& message, int grain) : std::runtime_error(message), grain_(grain) {}
  int grain() const { return grain_; }

 private:
  int grain_;
};

struct GridSpec {
  Vec3 lo;
  Vec3 hi;
  Vec3 cell_size;
  int nx, ny, nz;

  KOKKOS_INLINE_FUNCTION int cell_count() const { return nx * ny * nz; }
  KOKKOS_INLINE_FUNCTION bool contains(const Vec3& p) const {
    return p.x >= lo.x && p.x <= hi.x && p.y >= lo.y && p.y <= hi.y && p.z >= lo.z && p.z <= hi.z;
  }
  // Integer cell coordinate along one axis, for a point inside the domain
  // (the upper face belongs to the last cell).
  KOKKOS_INLINE_FUNCTION static int axis_cell(Real p, Real lo_, Real size, int n) {
    int c = static_cast<int>((p - lo_) / size);
    return c < n ? c : n - 1;
  }
  KOKKOS_INLINE_FUNCTION int cell_index(int cx, int cy, int cz) const { return (cz * ny + cy) * nx + cx; }
};

// Grid sized so that any two grains closer than min_cell_size lie in the same
// or adjacent cells (27-cell stencil).
inline GridSpec make_grid_spec(const Vec3& lo, const Vec3& hi, Real min_cell_size, long max_cells = 1L << 27) {
  if (!(min_cell_size > 0)) throw std::invalid_argument("cell grid: cell size must be > 0");
  if (!(hi.x > lo.x && hi.y > lo.y && hi.z > lo.z))
    throw std::invalid_argument("cell grid: domain upper corner must exceed the lower corner on every axis");
  auto cells_along = [&](Real extent) {
    const double n = std::floor(extent / min_cell_size);
    return n < 1 ? 1.0 : n;
  };
  const double nx = cells_along(hi.x - lo.x), ny = cells_along(hi.y - lo.y), nz = cells_along(hi.z - lo.z);
  if (nx * ny * nz > static_cast<double>(max_cells))
    throw std::invalid_argument("cell grid: the domain holds " + std::to_string(nx * ny * nz) +
                                " cells of size " + std::to_string(min_cell_size) + " m, more than the limit " +
                                std::to_string(max_cells) + "; shrink the domain to the region grains can reach");
  GridSpec g;
  g.lo = lo;
  g.hi = hi;
  g.nx = static_cast<int>(nx);
  g.ny = static_cast<int>(ny);
  g.nz = static_cast<int>(nz);
  g.cell_size = {(hi.x - lo.x) / g.nx, (hi.y - lo.y) / g.ny, (hi.z - lo.z) / g.nz};
  return g;
}

// Grains sorted by cell: the grains of cell c are sorted_grain[cell_start[c] ..
// cell_start[c+1]), in increasing index order.
struct CellBins {
  GridSpec grid{};
  DeviceView<int*> cell_start;    // cell_count + 1
  DeviceView<int*> cell_fill;     // cell_count: grains per cell, then scratch
  DeviceView<int*> grain_cell;    // grain_count
  DeviceView<int*> slot_in_cell;  // grain_count (scratch)
  DeviceView<int*> sorted_grain;  // grain_count

  CellBins() = default;
  CellBins(const GridSpec& g, int grain_count)
      : grid(g),
        cell_start("cell_start", g.cell_count() + 1),
        cell_fill("cell_fill", g.cell_count()),
        grain_cell("grain_cell", grain_count),
        slot_in_cell("slot_in_cell", grain_count),
        sorted_grain("sorted_grain", grain_count) {}
};

// Bins the grains. Returns -1 when all lie in the domain, else the lowest
// index of a grain outside it (nothing is binned then).
inline int bin_grains(const DeviceView<Vec3*>& position, CellBins& bins) {
  const int n = static_cast<int>(position.extent(0));
  const GridSpec g = bins.grid;
  const int ncell = g.cell_count();
  auto cell_start = bins.cell_start;
  auto cell_fill = bins.cell_fill;
  auto grain_cell = bins.grain_cell;
  auto slot_in_cell = bins.slot_in_cell;
  auto sorted_grain = bins.sorted_grain;
  using Policy = Kokkos::RangePolicy<ExecSpace>;

  int first_outside = n;
  Kokkos::parallel_reduce(
      "talus::binning::coverage", Policy(0, n),
      KOKKOS_LAMBDA(const int i, int& lowest) {
        if (!g.contains(position(i)) && i < lowest) lowest = i;
      },
      Kokkos::Min<int>(first_outside));
  if (first_outside < n) return first_outside;

  Kokkos::deep_copy(cell_fill, 0);
  Kokkos::parallel_for(
      "talus::binning::count", Policy(0, n), KOKKOS_LAMBDA(const int i) {
        const Vec3 p = position(i);
        const int c = g.cell_index(GridSpec::axis_cell(p.x, g.lo.x, g.cell_size.x, g.nx),
                                   GridSpec::axis_cell(p.y, g.lo.y, g.cell_size.y, g.ny),
                                   GridSpec::axis_cell(p.z, g.lo.z, g.cell_size.z, g.nz));
        grain_cell(i) = c;
        slot_in_cell(i) = Kokkos::atomic_fetch_add(&cell_fill(c), 1);  // integer: order fixed below
      });
  Kokkos::parallel_scan(
      "talus::binning::scan", Policy(0, ncell + 1), KOKKOS_LAMBDA(const int c, int& running, const bool final) {
        const int here = c < ncell ? cell_fill(c) : 0;
        if (final) cell_start(c) = running;
        running += here;
      });
  Kokkos::parallel_for(
      "talus::binning::place", Policy(0, n),
      KOKKOS_LAMBDA(const int i) { sorted_grain(cell_start(grain_cell(i)) + slot_in_cell(i)) = i; });
  // Insertion sort inside each cell: cells hold a handful of grains.
  Kokkos::parallel_for(
      "talus::binning::sort_cells", Policy(0, ncell), KOKKOS_LAMBDA(const int c) {
        const int begin = cell_start(c), end = cell_start(c + 1);
        for (int a = begin + 1; a < end; ++a) {
          const int key = sorted_grain(a);
          int b = a - 1;
          while (b >= begin && sorted_grain(b) > key) {
            sorted_grain(b + 1) = sorted_grain(b);
            --b;
          }
          sorted_grain(b + 1) = key;
        }
      });
  return -1;
}

}  // namespace talus
