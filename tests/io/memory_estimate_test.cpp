// The memory a run is refused or admitted by (io::estimated_device_bytes)
// against the Kokkos allocations of the run itself, counted by
// core::AllocationTracker from the engine's construction through steps that
// relist every contact: the estimate is never below the peak and at most 25 %
// above it, for sphero-polyhedra (a Voronoi column) and for spheres (a bed).
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <Kokkos_Core.hpp>

#include <string>

#include "core/allocation_tracker.hpp"
#include "io/engine_setup.hpp"
#include "io/first_listing.hpp"
#include "io/run_engine.hpp"
#include "io/scene_builder.hpp"
#include "io/scene_parser.hpp"

namespace {

struct Footprint {
  double estimate = 0, peak = 0;
  long grains = 0;
};

Footprint measure(const std::string& file, const std::vector<std::string>& overrides) {
  talus::io::Scene scene = talus::io::parse_scene_file(std::string(TALUS_SOURCE_DIR) + "/" + file, overrides);
  const talus::io::BuiltScene built = talus::io::prepare_scene(scene);
  Footprint f;
  f.estimate = talus::io::estimated_device_bytes(scene, built);
  f.grains = static_cast<long>(built.grains.size());
  talus::AllocationTracker tracker;
  tracker.start();
  {
    talus::io::RunEngine engine(scene, built);
    engine.run_steps(20);
    engine.rebuild_now();
    engine.run_steps(5);
    Kokkos::fence();
  }
  tracker.stop();
  f.peak = static_cast<double>(tracker.peak_bytes(talus::ExecSpace::memory_space::name()));
  return f;
}

void expect_estimate_bounds(const Footprint& f) {
  ASSERT_GT(f.peak, 0);
  EXPECT_GE(f.estimate, f.peak) << f.grains << " grains: estimate " << f.estimate << " B, allocations " << f.peak;
  EXPECT_LE(f.estimate, 1.25 * f.peak) << f.grains << " grains: estimate " << f.estimate << " B, allocations "
                                       << f.peak;
}

TEST(MemoryEstimate, PolyhedralColumnWithinAQuarterAboveItsAllocations) {
  // The default column (173 grains), and with larger buffers.
  expect_estimate_bounds(measure("configs/default.toml", {}));
  expect_estimate_bounds(measure("configs/default.toml", {"simulation.feature_pairs_per_grain=1500",
                                                          "simulation.pairs_per_grain=24"}));
}

// talus inspect --listing: where the first listing outgrows the scene's
// feature pair slots, the estimate with the grown buffer holds the peak of
// the engine's construction and that listing within a quarter, and the count
// listed does not depend on the buffer it was listed into.
TEST(MemoryEstimate, TheFirstListingsEstimateHoldsTheBufferItGrew) {
  const auto first_listing = [](const std::vector<std::string>& overrides, double& peak) {
    talus::io::Scene scene =
        talus::io::parse_scene_file(std::string(TALUS_SOURCE_DIR) + "/configs/default.toml", overrides);
    const talus::io::BuiltScene built = talus::io::prepare_scene(scene);
    talus::AllocationTracker tracker;
    tracker.start();
    const talus::io::FirstListing listing = talus::io::measure_first_listing(scene, built);
    tracker.stop();
    peak = static_cast<double>(tracker.peak_bytes(talus::ExecSpace::memory_space::name()));
    return listing;
  };
  double roomy_peak = 0, small_peak = 0;
  const auto roomy = first_listing({}, roomy_peak);
  const auto small = first_listing({"simulation.feature_pairs_per_grain=100"}, small_peak);
  EXPECT_GT(small.listed_feature_pairs, 100 * small.grains);  // it had to grow
  EXPECT_EQ(small.listed_feature_pairs, roomy.listed_feature_pairs);
  EXPECT_EQ(small.candidate_pairs, roomy.candidate_pairs);
  EXPECT_GE(small.feature_pair_slots, 2 * small.listed_feature_pairs);
  EXPECT_GE(small.device_bytes, small_peak);
  EXPECT_LE(small.device_bytes, 1.25 * small_peak);
  EXPECT_GE(roomy.device_bytes, roomy_peak);
  EXPECT_LE(roomy.device_bytes, 1.25 * roomy_peak);
}

TEST(MemoryEstimate, SphereBedWithinAQuarterAboveItsAllocations) {
  expect_estimate_bounds(measure("configs/bench/sphere_bed_1e4.toml", {"generators.bed.count=3000"}));
  expect_estimate_bounds(measure("configs/bench/sphere_bed_1e4.toml",
                                 {"generators.bed.count=3000", "simulation.pairs_per_grain=14"}));
}

}  // namespace
