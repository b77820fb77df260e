#pragma once
// Summary figures of a packing: what the column's docs and logs quote.
#include "core/voronoi_packing.hpp"

#include <cstddef>
#include <string>

namespace talus::core {

struct PackingReport {
  int cell_count = 0;        // seeds in the prism
  int rejected_count = 0;    // cells that gave no valid grain
  int removed_count = 0;     // valid grains removed at random
  int grain_count = 0;       // grains kept
  double prism_volume = 0.0;
  double solid_fraction = 0.0;            // sum of grain volumes / prism volume
  double equivalent_diameter_mean = 0.0;  // (6 V / pi)^(1/3), m
  double equivalent_diameter_std = 0.0;   // population standard deviation, m
  double vertices_mean = 0.0, edges_mean = 0.0, faces_mean = 0.0;
  int vertices_max = 0, edges_max = 0, faces_max = 0;
  double shortest_edge = 0.0;             // shortest core edge over all grains, m
  double memory_per_grain_bytes = 0.0;    // host Grain + shape heap
};

PackingReport make_packing_report(const Packing& packing);

// Multi-line, human-readable.
std::string format_packing_report(const PackingReport& report);

}  // namespace talus::core
