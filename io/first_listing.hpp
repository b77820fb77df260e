#pragma once
// What the engine's first listing of a scene holds, measured by building the
// step and listing the packing once (talus inspect --listing): the candidate
// pairs, the feature pairs listed (sphero-polyhedra), the slots the feature
// pair buffer takes for them (kernels/polyhedral/feature_pair_list.hpp grows
// it to a quarter more than a listing needs), and the memory estimate with
// that buffer. A listing later in a flow can need more (a collapsing column
// touches more pairs than its packing): the number is a floor.
#include "io/scene.hpp"
#include "io/scene_builder.hpp"
#include "io/scene_summary.hpp"

namespace talus::io {

// Builds the step of a prepared scene (io::prepare_scene) on the default
// execution space and lists its packing once.
FirstListing measure_first_listing(const Scene& scene, const BuiltScene& built);

}  // namespace talus::io
