#pragma once
// The step variants of each shape family, each family compiled in its own
// translation unit (core/sphere_step.cpp, core/polyhedral_step.cpp) from
// the inputs make_step_engine() resolves once for both.
#include <kernels/materials.hpp>
#include <kernels/rigid_wall.hpp>
#include <kernels/polyhedral/setup.hpp>
#include <kernels/step.hpp>
#include <kernels/step_variants.hpp>

#include <memory>
#include <vector>

namespace talus {

struct StepInputs {
  PhysicsSwitches switches;
  GrainState state;
  std::vector<RigidWall> walls;
  MaterialTable table;
  StepSettings step;
};

std::unique_ptr<StepEngine> make_sphere_step(StepInputs inputs);
std::unique_ptr<StepEngine> make_polyhedral_step(StepInputs inputs, const PolyhedralSetup& setup);

}  // namespace talus
