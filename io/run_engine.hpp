#pragma once
// The time loop behind a run: the scene file's built scene through
// io/engine_setup.hpp into core's one pipeline (core/simulation.hpp), which
// picks the shape family; the run driver steps it, samples it and
// checkpoints it through this class.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/simulation.hpp"
#include "io/checkpoint.hpp"
#include "io/h5_writer.hpp"
#include "io/scene.hpp"
#include "io/scene_builder.hpp"
#include <kernels/energy.hpp>
#include <kernels/engine_state.hpp>

namespace talus::io {

class RunEngine {
 public:
  // Throws std::invalid_argument (from the engine) when it refuses the scene.
  RunEngine(const Scene& scene, const BuiltScene& built);

  double time_step() const { return sim_.time_step(); }
  std::int64_t step_count() const { return sim_.step_count(); }
  double time() const { return sim_.time(); }
  void run_steps(std::int64_t steps) { sim_.run_steps(static_cast<long>(steps)); }
  EnergyReport energy() const { return sim_.energy(); }
  GrainFrame frame() const;  // host copy, angular velocity in the world frame
  std::string physics_name() const { return sim_.physics_name(); }
  std::int64_t grain_count() const { return sim_.step_engine().state().count; }
  // The work the step has done since it was built (talus bench).
  long pair_list_rebuilds() const { return sim_.pair_list_rebuilds(); }
  int candidate_pairs() const { return sim_.candidate_pairs(); }
  ContactWork contact_work() const { return sim_.step_engine().contact_work(); }

  // Checkpoints (kernels/step.hpp's StepEngine): a forced rebuild of the
  // lists, the state the next step reads, and its import at a step count.
  void rebuild_now() { sim_.step_engine().rebuild_now(); }
  EngineState export_state() const { return sim_.step_engine().export_state(); }
  void import_state(const EngineState& state, std::int64_t step);
  // Touching grain pairs and the force on j from i (before any rebuild_now).
  std::vector<PairForceRecord> touching_pair_forces() const { return sim_.step_engine().touching_pair_forces(); }
  // The walls now, and the load on each at the last step (empty unless the
  // scene records them: output.wall_loads).
  std::vector<RigidWall> walls() const { return sim_.step_engine().walls(); }
  std::vector<RigidWall> walls_at_time(double t) const { return sim_.step_engine().walls_at_time(t); }
  bool walls_move() const { return walls_move_; }
  std::vector<WallLoad> wall_loads() const { return sim_.step_engine().wall_loads(); }

 private:
  ::talus::Simulation sim_;
  bool walls_move_ = false;
};

std::unique_ptr<RunEngine> make_run_engine(const Scene& scene, const BuiltScene& built);

// The engine's blocks of a checkpoint (stored under "engine.<name>"), for
// RunEngine::import_state.
EngineState engine_state_of(const Checkpoint& checkpoint);

}  // namespace talus::io
