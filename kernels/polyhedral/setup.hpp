#pragma once
// What the polyhedral contact model takes beyond the step's own arguments,
// and how its evaluation passes spread a grain pair's entries over threads.
#include <kernels/config.hpp>
#include <kernels/shape_table.hpp>
#include <kernels/state.hpp>

#include <stdexcept>
#include <string>

namespace talus {

// How the evaluation passes spread the entries of a grain pair over threads.
enum class GrainPairParallelism {
  ThreadPerPair,  // one thread walks a grain pair's entries in list order (CPUs)
  TeamPerPair,    // a team per grain pair lists its feature pairs and its exact evaluations (GPUs)
};

// The backend's choice: teams where the memory is not the host's (a GPU).
inline GrainPairParallelism default_grain_pair_parallelism() {
  return Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible ? GrainPairParallelism::ThreadPerPair
                                                                            : GrainPairParallelism::TeamPerPair;
}

// Lanes of a team per grain pair (the listing, ExactEvaluationScan): a warp
// on a GPU, one thread on a CPU (where the team path runs only to be tested).
inline int grain_pair_lanes() { return Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible ? 1 : 32; }

// The family's setup, passed to the step's constructor: the grains' shapes
// (indexed by GrainState::shape_id), the size of the feature pair buffer and
// the listing margin (the Verlet margin 2 alpha, docs/contact_model.md).
struct PolyhedralSetup {
  ShapeTable shapes;
  int feature_pair_capacity = 0;
  int springs_per_pair = 16;  // spring records per candidate grain pair at the start (they grow as needed; the engine passes core::kSpringsPerPairAtStart)
  Real margin = 0;
  bool skip_by_clearance = true;  // the geometry pass's skip; off only to test that it changes nothing
  GrainPairParallelism parallelism = default_grain_pair_parallelism();  // the other one only to test it
};

namespace polyhedral {

// Every grain's shape id must index the shape table.
inline void check_shape_ids(const GrainState& s, const ShapeTable& t) {
  auto shape = s.shape_id;
  const int n_shapes = t.shape_count;
  int bad = -1;
  Kokkos::parallel_reduce(
      "talus::polyhedral::setup::check_shape_ids", Kokkos::RangePolicy<ExecSpace>(0, s.count),
      KOKKOS_LAMBDA(const int i, int& b) {
        if ((shape(i) < 0 || shape(i) >= n_shapes) && i > b) b = i;
      },
      Kokkos::Max<int>(bad));
  if (bad >= 0)
    throw std::invalid_argument("PolyhedralContacts: grain " + std::to_string(bad) + " has a shape id outside [0, " +
                                std::to_string(n_shapes) + ") of the shape table");
}

}  // namespace polyhedral
}  // namespace talus
