#pragma once
// The time loop on the host, for every shape family. make_step_engine() is
// the one pipeline from a scene description to the compiled step: it
// validates the scene once, resolves the physics (the effects the materials
// and walls call for, and the shape family: spheres when every shape is a
// sphere, else sphero-polyhedra with spheres as point cores), picks and
// checks the time step (docs/time_step.md), converts walls and grains once,
// and builds the step variant. A Simulation holds that step and runs stages
// (a fixed time, or until the kinetic energy falls below a threshold),
// calling analysis hooks every N steps.
#include "core/impact_bound.hpp"
#include "core/scene_description.hpp"
#include "core/shape.hpp"

#include <kernels/energy.hpp>
#include <kernels/materials.hpp>
#include <kernels/polyhedral/setup.hpp>
#include <kernels/step.hpp>

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace talus {

struct SimulationSettings {
  double time_step = 0;             // s; 0 selects the automatic time step
  double time_step_safety = 0.05;   // automatic dt = safety * sqrt(m_min / Kn_max)
  int pairs_per_grain = 0;          // candidate pair (and history) slots per grain; 0: core::default_pairs_per_grain
  int feature_pairs_per_grain = 1000;  // listed feature pair slots per grain (sphero-polyhedra)
  int springs_per_pair = core::kSpringsPerPairAtStart;  // spring records per candidate grain pair at the start (they grow)
  bool track_energy = true;         // dissipation bookkeeping (energy balance)
  bool record_wall_loads = false;   // the load on each wall at the end of each advance (kernels/wall_load.hpp)
  long rest_check_interval = 100;   // steps between kinetic energy checks in run_until_rest
  bool skip_by_clearance = true;    // skip feature pairs proven apart (docs/polyhedral_step.md); off only in tests
  // Thread or team per grain pair: the backend's choice; the other only in tests.
  GrainPairParallelism parallelism = default_grain_pair_parallelism();
};

// The effects a scene uses and its shape family, which select the step variant.
struct ResolvedPhysics {
  bool friction = false;  // some material has friction > 0 and Kt > 0
  bool damping = false;   // some material has a damping ratio > 0
  bool walls = false;
  bool track_energy = false;
  bool polyhedra = false;  // some shape is not a sphere
  std::string family() const { return polyhedra ? "polyhedra" : "spheres"; }
};

ResolvedPhysics resolve_physics(const SceneDescription& scene, const SimulationSettings& settings);

// Device state of the scene's grains: angular velocity turned into the body
// frame, bounding radius from the shape (core::bounding_radius).
GrainState make_grain_state(const SceneDescription& scene);

// What bounds the time step of a scene (docs/time_step.md): the lightest
// grain, the stiffest material, the time scale sqrt(m_min / Kn_max), and the
// explicit scheme's limit for the stiffest, lightest, most damped single
// contact, 2 (sqrt(1 + zeta^2) - zeta) / sqrt(k / m_red) (necessary, not
// sufficient: a grain in a packing carries several contacts). Validates the
// scene.
struct TimeStepBounds {
  double lightest_mass = 0;    // kg
  double stiffest = 0;         // largest normal stiffness of a grain or wall material, N/m
  double time_scale = 0;       // s
  double stability_limit = 0;  // s
  ImpactBound impact;          // the fastest impact's depth and the dt that keeps it held (core/impact_bound.hpp)
};
TimeStepBounds time_step_bounds(const SceneDescription& scene);

// A step and the time step it was built for.
struct BuiltStep {
  std::unique_ptr<StepEngine> engine;
  ResolvedPhysics physics;
  double time_step = 0;
  double stability_limit = 0;
};

// The one pipeline from a scene to its step (the header). Throws
// std::invalid_argument saying what is wrong.
BuiltStep make_step_engine(const SceneDescription& scene, const SimulationSettings& settings);

class Simulation;
struct AnalysisHook {
  long every_steps = 0;
  std::function<void(const Simulation&)> call;
};

class Simulation {
 public:
  Simulation(const SceneDescription& scene, const SimulationSettings& settings = {});
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  double time_step() const { return step_.time_step; }
  double stability_limit() const { return step_.stability_limit; }
  double time() const { return static_cast<double>(steps_) * step_.time_step; }
  long step_count() const { return steps_; }
  const ResolvedPhysics& physics() const { return step_.physics; }
  std::string physics_name() const;
  long pair_list_rebuilds() const;
  int candidate_pairs() const;

  void run_steps(long steps, const std::vector<AnalysisHook>& hooks = {});
  // Runs for `duration` seconds (rounded to whole steps).
  void run_for(double duration, const std::vector<AnalysisHook>& hooks = {});
  // Runs until the kinetic energy is below `kinetic_threshold` (J), checked
  // every rest_check_interval steps, or until max_duration has passed.
  // Returns true when rest was reached.
  bool run_until_rest(double kinetic_threshold, double max_duration, const std::vector<AnalysisHook>& hooks = {});

  EnergyReport energy() const;
  std::vector<GrainDescription> grains() const;  // host copy of the current state

  // The step itself (checkpoints: rebuild_now, export_state, import_state).
  StepEngine& step_engine() { return *step_.engine; }
  const StepEngine& step_engine() const { return *step_.engine; }
  // After import_state: the step count the imported state was taken at.
  void set_step_count(long steps) { steps_ = steps; }

 private:
  SimulationSettings settings_;
  BuiltStep step_;
  long steps_ = 0;
};

}  // namespace talus
