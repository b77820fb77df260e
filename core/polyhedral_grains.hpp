#pragma once
// Host side of the polyhedral step: scenes of sphero-polyhedral grains (boxes,
// hulls, Voronoi packings) flattened into the device shape table and grain
// state, and the compile-time physics variant of Step<..., PolyhedronFamily>
// that the scene needs.
//
// core/simulation (the sphere time loop) takes sphere grains only, so the
// polyhedral step is built here and driven through the StepEngine interface
// (advance, energy, state).
#include "core/shape.hpp"
#include "core/simulation.hpp"
#include "core/voronoi_packing.hpp"

#include <kernels/polyhedron_family.hpp>
#include <kernels/step.hpp>

#include <array>
#include <memory>
#include <vector>

namespace talus {

// The kernel layer's description of one core (body frame), from a host shape.
// Throws std::invalid_argument where the shape has no positive sphero-radius.
ShapeCoreInput to_shape_core_input(const core::Shape& body_shape);

struct PolyhedralGrainDescription {
  int shape_id = 0;  // index into PolyhedralScene::shapes
  Array3 position{0, 0, 0};                       // centre of mass, world
  std::array<double, 4> orientation{1, 0, 0, 0};  // unit quaternion w, x, y, z: body -> world
  Array3 velocity{0, 0, 0};
  Array3 angular_velocity{0, 0, 0};  // WORLD frame
  double mass = 0;
  Array3 principal_inertia{0, 0, 0};  // body frame (the shape's axes)
  int material_id = 0;
};

struct PolyhedralScene {
  std::vector<core::Shape> shapes;  // body frames: origin at the centre of mass, principal axes
  std::vector<PolyhedralGrainDescription> grains;
  std::vector<Material> materials;
  std::vector<WallDescription> walls;
  Array3 gravity{0, 0, -9.81};
  Array3 domain_lo{0, 0, 0};  // every grain centre must stay inside the domain
  Array3 domain_hi{0, 0, 0};
  // Candidate pair skin and feature listing margin (DESIGN.md's 2 alpha), m;
  // 0 selects 0.1 x the largest sphero-radius-dilated core radius.
  double skin = 0;
};

// Adds a grain of `shape` (given in any frame) of uniform `density`: the shape
// is moved to its body frame, and placed so that a point x of the shape's own
// coordinates lands at position + R(orientation) x. Returns the grain index.
int add_polyhedral_grain(PolyhedralScene& scene, const core::Shape& shape, double density, int material_id = 0,
                         const Array3& position = {0, 0, 0},
                         const std::array<double, 4>& orientation = {1, 0, 0, 0});

// Adds every grain of a Voronoi packing (each its own shape) at its pose.
void add_voronoi_packing(PolyhedralScene& scene, const core::Packing& packing, double density, int material_id = 0);

struct PolyhedralStepSettings {
  double time_step = 0;                // s, > 0 and below polyhedral_stability_limit
  int pairs_per_grain = 16;            // candidate pair slots per grain
  int feature_pairs_per_grain = 1000;  // listed feature pair slots per grain (a fresh Voronoi packing lists ~600)
  bool track_energy = true;
  bool skip_by_clearance = true;       // skip feature pairs proven apart (kernels/README.md); off only in tests
  // Thread or team per grain pair: the backend's choice; the other only in tests.
  GrainPairParallelism parallelism = default_grain_pair_parallelism();
};

// The explicit scheme's limit for the stiffest, lightest, most damped single
// contact: 2 (sqrt(1 + zeta^2) - zeta) / sqrt(k / m_red). Necessary, not
// sufficient: a grain carries several contacts at once.
double polyhedral_stability_limit(const PolyhedralScene& scene);

// Validates the scene (throws std::invalid_argument saying what is wrong) and
// builds the step variant it needs (friction, damping, walls, energy).
std::unique_ptr<StepEngine> make_polyhedral_step(const PolyhedralScene& scene, const PolyhedralStepSettings& settings);

// The device shape table of a scene (shape ids as in the scene), and the
// device grain state (bounding radius = core radius + sphero-radius).
ShapeTable make_shape_table(const PolyhedralScene& scene);
GrainState make_polyhedral_grain_state(const PolyhedralScene& scene);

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
FeaturePairCensus census_feature_pairs(const PolyhedralScene& scene, const GrainState& state);

}  // namespace talus
