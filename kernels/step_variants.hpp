#pragma once
// The scene's physics picks one compiled variant of the step at start-up:
// 16 instantiations per shape family (friction, damping, walls, energy
// bookkeeping), so a disabled effect costs no branch, memory or launch.
#include <kernels/step.hpp>

#include <memory>
#include <vector>

namespace talus {

struct PhysicsSwitches {
  bool friction = false;
  bool damping = false;
  bool walls = false;
  bool track_energy = false;
};

namespace detail {
template <class Family, bool Friction, bool Damping, bool Walls, bool TrackEnergy>
std::unique_ptr<StepEngine> make_step(GrainState s, const std::vector<RigidWall>& walls, MaterialTable table,
                                      const StepSettings& settings, const typename Family::Setup& setup) {
  using Physics = PhysicsPolicy<Friction, Damping, Walls, TrackEnergy, Family>;
  return std::make_unique<Step<Physics>>(std::move(s), walls, std::move(table), settings, setup);
}
}  // namespace detail

template <class Family>
std::unique_ptr<StepEngine> make_step_variant(const PhysicsSwitches& p, GrainState s,
                                              const std::vector<RigidWall>& walls, MaterialTable table,
                                              const StepSettings& settings, const typename Family::Setup& setup) {
  using Factory = std::unique_ptr<StepEngine> (*)(GrainState, const std::vector<RigidWall>&, MaterialTable,
                                                  const StepSettings&, const typename Family::Setup&);
  // Indexed friction*8 + damping*4 + walls*2 + energy.
  static const Factory factories[16] = {
      detail::make_step<Family, false, false, false, false>, detail::make_step<Family, false, false, false, true>,
      detail::make_step<Family, false, false, true, false>,  detail::make_step<Family, false, false, true, true>,
      detail::make_step<Family, false, true, false, false>,  detail::make_step<Family, false, true, false, true>,
      detail::make_step<Family, false, true, true, false>,   detail::make_step<Family, false, true, true, true>,
      detail::make_step<Family, true, false, false, false>,  detail::make_step<Family, true, false, false, true>,
      detail::make_step<Family, true, false, true, false>,   detail::make_step<Family, true, false, true, true>,
      detail::make_step<Family, true, true, false, false>,   detail::make_step<Family, true, true, false, true>,
      detail::make_step<Family, true, true, true, false>,    detail::make_step<Family, true, true, true, true>};
  const int index = (p.friction ? 8 : 0) + (p.damping ? 4 : 0) + (p.walls ? 2 : 0) + (p.track_energy ? 1 : 0);
  return factories[index](std::move(s), walls, std::move(table), settings, setup);
}

}  // namespace talus
