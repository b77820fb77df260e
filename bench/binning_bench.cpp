// Micro-benchmarks of the broad phase (Google Benchmark): binning the grains
// into the cell grid (kernels/binning.hpp) and building the candidate pair
// list from the bins (kernels/pair_list.hpp), the two halves of a step's
// rebuild, for N = 1e4 and 1e5 spheres.
//
//   OMP_NUM_THREADS=2 OMP_PROC_BIND=false build/<dir>/bench/talus_binning_bench --benchmark_min_time=0.2
//
// The spheres (radius 1 mm) lie uniformly at random in a cube filled to a
// solid fraction of 0.6, as in a packing (they overlap, which the broad
// phase does not look at). Their index order is random (neighbours lie
// anywhere in memory), or follows the grid's cells, z-major, as a packing
// built layer by layer is numbered (neighbours lie close in memory). Grid,
// skin and pair capacity are the sphere step's: cells of at least
// 2 r_max + skin, skin = 0.1 d (core::default_skin), 8 candidate pair slots
// per grain. Each iteration ends with Kokkos::fence(), so it times the
// finished work; items/s is grains per second.
#include <benchmark/benchmark.h>

#include <Kokkos_Core.hpp>
#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <kernels/binning.hpp>
#include <kernels/constants.hpp>
#include <kernels/pair_list.hpp>

namespace {

using namespace talus;

constexpr Real kRadius = 0.001;        // m
constexpr Real kSkin = 0.2 * kRadius;  // 0.1 d, the sphere step's default
constexpr Real kSolidFraction = 0.6;
constexpr int kPairSlotsPerGrain = 8;  // the sphere step's default

enum class Order { Random, Cells };

const char* order_name(Order order) { return order == Order::Random ? "random_order" : "cell_order"; }

// n random spheres in the cube [0, L]^3 of solid fraction kSolidFraction,
// each centre at least a radius from the cube's faces, numbered in `order`.
struct SphereBox {
  Real side = 0;
  DeviceView<Vec3*> position;
  DeviceView<Real*> radius;

  SphereBox(int n, Order order) : position("bench_position", n), radius("bench_radius", n) {
    side = std::cbrt(n * (4.0 / 3.0) * kPi * kRadius * kRadius * kRadius / kSolidFraction);
    std::mt19937_64 engine(static_cast<unsigned>(n));
    std::uniform_real_distribution<Real> coordinate(kRadius, side - kRadius);
    std::vector<Vec3> p(n);
    for (Vec3& x : p) x = {coordinate(engine), coordinate(engine), coordinate(engine)};
    if (order == Order::Cells) {
      const GridSpec g = grid();
      auto cell = [&g](const Vec3& x) {
        return g.cell_index(GridSpec::axis_cell(x.x, g.lo.x, g.cell_size.x, g.nx),
                            GridSpec::axis_cell(x.y, g.lo.y, g.cell_size.y, g.ny),
                            GridSpec::axis_cell(x.z, g.lo.z, g.cell_size.z, g.nz));
      };
      std::stable_sort(p.begin(), p.end(), [&cell](const Vec3& a, const Vec3& b) { return cell(a) < cell(b); });
    }
    auto mirror = Kokkos::create_mirror_view(position);
    for (int i = 0; i < n; ++i) mirror(i) = p[i];
    Kokkos::deep_copy(position, mirror);
    Kokkos::deep_copy(radius, kRadius);
  }

  GridSpec grid() const { return make_grid_spec({0, 0, 0}, {side, side, side}, 2 * kRadius + kSkin); }
};

void require_binned(const int outside) {
  if (outside >= 0)
    throw std::runtime_error("binning_bench: grain " + std::to_string(outside) + " is outside the grid");
}

void require_listed(const int needed, const PairList& list) {
  if (needed > list.capacity)
    throw std::runtime_error("binning_bench: " + std::to_string(needed) + " candidate pairs exceed the capacity " +
                             std::to_string(list.capacity));
}

void grid_counters(benchmark::State& state, const GridSpec& g, const int n) {
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["grains"] = n;
  state.counters["cells"] = g.cell_count();
  state.counters["grains_per_cell"] = double(n) / g.cell_count();
}

// bin_grains: the coverage check, count, scan, place and the sort inside
// each cell.
void bin(benchmark::State& state, Order order) {
  const int n = static_cast<int>(state.range(0));
  const SphereBox box(n, order);
  CellBins bins(box.grid(), n);
  require_binned(bin_grains(box.position, bins));
  for (auto _ : state) {
    int outside = bin_grains(box.position, bins);
    Kokkos::fence();
    benchmark::DoNotOptimize(outside);
  }
  grid_counters(state, bins.grid, n);
}

// build_pair_list from bins made once: the 27-cell search counted and
// filled, the rows sorted, the index by second grain, the reference
// positions.
void build_pairs(benchmark::State& state, Order order) {
  const int n = static_cast<int>(state.range(0));
  const SphereBox box(n, order);
  CellBins bins(box.grid(), n);
  require_binned(bin_grains(box.position, bins));
  PairList list(n, kPairSlotsPerGrain * n);
  require_listed(build_pair_list(bins, box.position, box.radius, kSkin, list), list);
  int pairs = 0;
  for (auto _ : state) {
    pairs = build_pair_list(bins, box.position, box.radius, kSkin, list);
    Kokkos::fence();
    benchmark::DoNotOptimize(pairs);
  }
  grid_counters(state, bins.grid, n);
  state.counters["candidate_pairs_per_grain"] = double(pairs) / n;
}

// Both, as the step's rebuild runs them.
void bin_and_build_pairs(benchmark::State& state, Order order) {
  const int n = static_cast<int>(state.range(0));
  const SphereBox box(n, order);
  CellBins bins(box.grid(), n);
  PairList list(n, kPairSlotsPerGrain * n);
  require_binned(bin_grains(box.position, bins));
  require_listed(build_pair_list(bins, box.position, box.radius, kSkin, list), list);
  int pairs = 0;
  for (auto _ : state) {
    int outside = bin_grains(box.position, bins);
    pairs = build_pair_list(bins, box.position, box.radius, kSkin, list);
    Kokkos::fence();
    benchmark::DoNotOptimize(outside);
    benchmark::DoNotOptimize(pairs);
  }
  grid_counters(state, bins.grid, n);
  state.counters["candidate_pairs_per_grain"] = double(pairs) / n;
}

}  // namespace

int main(int argc, char** argv) {
  Kokkos::ScopeGuard kokkos(argc, argv);
  for (const Order order : {Order::Random, Order::Cells}) {
    const std::string suffix = std::string("/") + order_name(order);
    for (auto* b : {benchmark::RegisterBenchmark(("Binning/bin_grains" + suffix).c_str(), bin, order),
                    benchmark::RegisterBenchmark(("PairList/build_pair_list" + suffix).c_str(), build_pairs, order),
                    benchmark::RegisterBenchmark(("Rebuild/bin_grains_and_build_pair_list" + suffix).c_str(),
                                                 bin_and_build_pairs, order)})
      b->Arg(10000)->Arg(100000)->Unit(benchmark::kMicrosecond)->UseRealTime();
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
