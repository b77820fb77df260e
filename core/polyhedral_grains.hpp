#pragma once
// The sphero-polyhedral family's host side beyond the shared pipeline of
// core/simulation.hpp: the device shape table of a scene, and a census of the
// feature pair listing (diagnostics for benchmarks and tests).
#include "core/scene_description.hpp"
#include "core/shape.hpp"

#include <kernels/shape_table.hpp>
#include <kernels/state.hpp>

namespace talus {

// The kernel layer's description of one core (body frame), from a host shape.
// Throws std::invalid_argument where the shape has no positive sphero-radius.
ShapeCoreInput to_shape_core_input(const core::Shape& body_shape);

// The device shape table of a scene (shape ids as in the scene).
ShapeTable make_shape_table(const SceneDescription& scene);

// Counts of the feature pair listing at the current state of a step: a fresh
// candidate pair list (skin as the scene's) and its feature pairs.
struct FeaturePairCensus {
  int candidate_pairs = 0;
  int touching_pairs = 0;         // grain pairs with at least one contact
  long listed = 0;                // feature pairs listed over all candidate pairs
  long listed_in_touching = 0;    // feature pairs listed over touching grain pairs
  long contacts = 0;              // touching feature pairs
  long exact_tests = 0;           // exact feature distances computed by the listing
  long within_reach = 0;          // listed with separation <= r_i + r_j: evaluated exactly by a step right
                                  // after a listing (the others are skipped until the grains move)
  double listed_per_touching_pair() const { return touching_pairs ? double(listed_in_touching) / touching_pairs : 0; }
};
FeaturePairCensus census_feature_pairs(const SceneDescription& scene, const GrainState& state);

}  // namespace talus
