// The sphero-polyhedral family's step variants
// (kernels/polyhedral/polyhedral_contacts.hpp).
#include "core/family_steps.hpp"

#include <kernels/polyhedral/polyhedral_contacts.hpp>

#include <utility>

namespace talus {

std::unique_ptr<StepEngine> make_polyhedral_step(StepInputs in, const PolyhedralSetup& setup) {
  return make_step_variant<PolyhedronFamily>(in.switches, std::move(in.state), in.walls, std::move(in.table), in.step,
                                             setup);
}

}  // namespace talus
