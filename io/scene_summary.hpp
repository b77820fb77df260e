#pragma once
// What a built scene holds, in numbers: what `talus inspect` prints and the
// one-screen summary at the start of `talus run`.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "io/scene.hpp"
#include "io/scene_builder.hpp"

namespace talus::io {

struct ShapeStatistics {
  std::int64_t polyhedra = 0, spheres = 0;
  double vertices_mean = 0, edges_mean = 0, faces_mean = 0;
  std::int64_t vertices_max = 0, edges_max = 0, faces_max = 0;
  double sphero_radius_min = 0, sphero_radius_max = 0;
  double bounding_radius_min = 0, bounding_radius_max = 0;
};

struct GeneratorSummary {
  std::string name;
  std::int64_t cells = 0, rejected = 0, removed = 0, grains = 0;
  double prism_volume = 0, solid_fraction = 0;
  double equivalent_diameter_mean = 0, equivalent_diameter_std = 0;
};

struct FillSummary {
  std::string name;
  std::int64_t grains = 0;
  double region_volume = 0, solid_fraction = 0;
};

// The engine's first listing of the packing, measured (io/first_listing.hpp).
struct FirstListing {
  std::int64_t grains = 0;
  std::int64_t candidate_pairs = 0;
  std::int64_t listed_feature_pairs = 0;  // 0 for spheres
  std::int64_t feature_pair_slots = 0;    // of both lists (current, previous) after the listing
  double seconds = 0;                     // building the step and listing, on this backend
  double device_bytes = 0;                // estimated_device_bytes with the slots above
};

struct SceneSummary {
  std::string source;
  std::int64_t grains = 0, shapes = 0;
  double total_mass = 0, solid_volume = 0;
  Vector3 lo{0, 0, 0}, hi{0, 0, 0};
  Vector3 domain_lo{0, 0, 0}, domain_hi{0, 0, 0};
  std::vector<std::string> periodic;  // the domain's periodic axes
  ShapeStatistics shape_statistics;
  std::vector<GeneratorSummary> generators;  // columns
  std::vector<FillSummary> fills;
  double dt = 0, time_scale = 0, stability_limit = 0;
  ImpactBound impact;
  std::string dt_reason;
  std::string end;  // "duration 0.6 s" or "rest (E_kin < 1e-06 of peak), at most 5 s"
  std::int64_t steps = 0;  // planned (at most, for rest)
  std::int64_t frames = 0;
  double device_bytes = 0;
  std::int64_t feature_pairs_per_grain = 0;  // the slots a run starts with (polyhedra)
  // The predicted wall time of the steps on this device (io/cost_model.hpp),
  // filled by the command that knows the device; unknown: no measurement.
  bool cost_known = false;
  double cost_low_seconds = 0, cost_high_seconds = 0;
  std::string cost;  // the summary's sentence
  std::optional<FirstListing> first_listing;  // measured on request (talus inspect --listing)
};

// Steps a run takes at most: the end condition's time in whole steps of dt.
std::int64_t planned_steps(const Scene& scene, double dt);

SceneSummary summarize(const Scene& scene, const BuiltScene& built);
std::string format_summary(const SceneSummary& summary, const std::string& backend, std::int64_t threads);
std::string format_summary_json(const SceneSummary& summary);

}  // namespace talus::io
