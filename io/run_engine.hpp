#pragma once
// The time loop behind a run, whichever shape family the scene needs: a
// scene of spheres only takes the sphere path (core/simulation.hpp), any
// sphero-polyhedron puts every grain on the polyhedral step
// (core/polyhedral_grains.hpp; a sphere is a single-vertex core there).
#include <cstdint>
#include <memory>
#include <string>

#include "io/h5_writer.hpp"
#include "io/scene.hpp"
#include "io/scene_builder.hpp"
#include <kernels/energy.hpp>
#include <kernels/engine_state.hpp>

namespace talus::io {

class RunEngine {
 public:
  virtual ~RunEngine() = default;
  virtual double time_step() const = 0;
  virtual std::int64_t step_count() const = 0;
  double time() const { return static_cast<double>(step_count()) * time_step(); }
  virtual void run_steps(std::int64_t steps) = 0;
  virtual EnergyReport energy() const = 0;
  virtual GrainFrame frame() const = 0;  // host copy, angular velocity in the world frame
  virtual std::string physics_name() const = 0;

  // Checkpoints (kernels/step.hpp's StepEngine): a forced rebuild of the
  // lists, the state the next step reads, and its import at a step count.
  virtual void rebuild_now() = 0;
  virtual EngineState export_state() const = 0;
  virtual void import_state(const EngineState& state, std::int64_t step) = 0;
  // Touching grain pairs and the force on j from i (before any rebuild_now).
  virtual std::vector<PairForceRecord> touching_pair_forces() const = 0;
};

// True if the scene needs the polyhedral step.
bool needs_polyhedral_step(const BuiltScene& built);

// Throws std::invalid_argument (from the engine) when it refuses the scene.
std::unique_ptr<RunEngine> make_run_engine(const Scene& scene, const BuiltScene& built);

}  // namespace talus::io
