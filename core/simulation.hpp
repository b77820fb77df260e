#pragma once
// The time loop on the host. A Simulation is built from plain host
// descriptions of grains, materials and walls (no Eigen, no views), resolves
// which compile-time physics variant of the step the scene needs, picks the
// time step, and runs stages (a fixed time, or until the kinetic energy falls
// below a threshold), calling analysis hooks every N steps.
#include <kernels/energy.hpp>
#include <kernels/materials.hpp>
#include <kernels/step.hpp>

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace talus {

using Array3 = std::array<double, 3>;

struct GrainDescription {
  Array3 position{0, 0, 0};
  Array3 velocity{0, 0, 0};
  Array3 angular_velocity{0, 0, 0};          // WORLD frame (the device keeps it in the body frame)
  std::array<double, 4> orientation{1, 0, 0, 0};  // unit quaternion w, x, y, z: body -> world
  double mass = 0;
  Array3 principal_inertia{0, 0, 0};
  double bounding_radius = 0;
  int shape_id = 0;  // 0: sphere (the only family so far)
  int material_id = 0;
};

// A solid sphere of uniform density: m = 4/3 pi r^3 rho, I = 2/5 m r^2.
GrainDescription make_sphere(const Array3& centre, double radius, double density, int material_id = 0,
                             const Array3& velocity = {0, 0, 0}, const Array3& angular_velocity = {0, 0, 0});

struct WallDescription {
  Array3 point{0, 0, 0};
  Array3 normal{0, 0, 1};  // points to the grains' side; normalised on input
  Material material;
};

struct SceneDescription {
  std::vector<GrainDescription> grains;
  std::vector<Material> materials;  // indexed by GrainDescription::material_id
  std::vector<WallDescription> walls;
  Array3 gravity{0, 0, -9.81};
  Array3 domain_lo{0, 0, 0};  // every grain centre must stay inside the domain
  Array3 domain_hi{0, 0, 0};
  double skin = 0;  // pair list margin in m; 0 selects 0.1 x the largest grain diameter
};

struct SimulationSettings {
  double time_step = 0;             // s; 0 selects the automatic time step
  double time_step_safety = 0.05;   // automatic dt = safety * sqrt(m_min / Kn_max)
  int pairs_per_grain = 8;          // candidate pair (and history) slots per grain
  bool track_energy = true;         // dissipation bookkeeping (energy balance)
  long rest_check_interval = 100;   // steps between kinetic energy checks in run_until_rest
};

// The effects a scene uses, which select the step variant.
struct ResolvedPhysics {
  bool friction = false;  // some material has friction > 0 and Kt > 0
  bool damping = false;   // some material has restitution < 1
  bool walls = false;
  bool track_energy = false;
  std::string family = "spheres";
};

ResolvedPhysics resolve_physics(const SceneDescription& scene, const SimulationSettings& settings);

// Device state of the given grains (angular velocity turned into the body frame).
GrainState make_grain_state(const std::vector<GrainDescription>& grains);

// sqrt(m_min / Kn_max): the time scale of the stiffest grain on the lightest.
double contact_time_scale(const SceneDescription& scene);
// Explicit scheme's limit for the stiffest, lightest, most damped contact:
// dt < 2 (sqrt(1 + zeta^2) - zeta) / omega, omega = sqrt(k_pair / m_red).
// Necessary, not sufficient, in packings where a grain has many contacts.
double stability_limit(const SceneDescription& scene);
// The same over given materials and walls, for the lightest grain mass m_min
// (every shape family's time loop uses it).
double stability_limit(const std::vector<Material>& materials, const std::vector<WallDescription>& walls,
                       double m_min);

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

  double time_step() const { return dt_; }
  double stability_limit() const { return stability_limit_; }
  double time() const { return static_cast<double>(steps_) * dt_; }
  long step_count() const { return steps_; }
  const ResolvedPhysics& physics() const { return physics_; }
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
  StepEngine& step_engine() { return *engine_; }
  const StepEngine& step_engine() const { return *engine_; }
  // After import_state: the step count the imported state was taken at.
  void set_step_count(long steps) { steps_ = steps; }

 private:
  SimulationSettings settings_;
  ResolvedPhysics physics_;
  double dt_ = 0;
  double stability_limit_ = 0;
  long steps_ = 0;
  std::unique_ptr<StepEngine> engine_;
};

}  // namespace talus
