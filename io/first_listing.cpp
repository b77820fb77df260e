#include "io/first_listing.hpp"

#include <Kokkos_Core.hpp>

#include <algorithm>
#include <chrono>

#include "core/shape.hpp"
#include "core/simulation.hpp"
#include "io/engine_setup.hpp"

namespace talus::io {

FirstListing measure_first_listing(const Scene& scene, const BuiltScene& built) {
  const auto t0 = std::chrono::steady_clock::now();
  ::talus::Simulation sim(engine_scene(scene, built), engine_settings(scene, built));
  sim.step_engine().rebuild_now();
  Kokkos::fence();
  FirstListing out;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.grains = static_cast<std::int64_t>(built.grains.size());
  out.candidate_pairs = sim.candidate_pairs();
  const ContactWork work = sim.step_engine().contact_work();
  out.listed_feature_pairs = work.listed_feature_pairs;
  out.feature_pair_slots = work.feature_pair_slots;
  // The estimate counts the scene's feature pair slots per grain, each in
  // both lists (current and previous, for the history); the step's
  // feature_pair_slots sums the two lists' capacities.
  const bool polyhedra = !core::all_spheres(built.shapes);
  const double planned = 2.0 * static_cast<double>(scene.simulation.feature_pairs_per_grain) * out.grains;
  const double per_slot = polyhedra ? 0.5 * kFeaturePairSlotBytes : 0.0;
  out.device_bytes = estimated_device_bytes(scene, built) +
                     per_slot * std::max(0.0, static_cast<double>(out.feature_pair_slots) - planned);
  return out;
}

}  // namespace talus::io
