// The sphere family's step variants (kernels/sphere_contact.hpp).
#include "core/family_steps.hpp"

#include <kernels/sphere_contact.hpp>

#include <utility>

namespace talus {

std::unique_ptr<StepEngine> make_sphere_step(StepInputs in) {
  return make_step_variant<SphereFamily>(in.switches, std::move(in.state), in.walls, std::move(in.table), in.step,
                                         SphereSetup{});
}

}  // namespace talus
