#pragma once
// The restitution of the linear spring-dashpot, e = exp(-pi zeta / sqrt(1 -
// zeta^2)), and its inverse (docs/contact_model.md, "Dashpot"). Plain C++,
// no Kokkos: host-only code (the scene files) uses it too.
#include <kernels/constants.hpp>

#include <cmath>
#include <stdexcept>
#include <string>

namespace talus {

inline double damping_ratio_from_restitution(double e) {
  if (!(e > 0 && e <= 1))
    throw std::invalid_argument("restitution " + std::to_string(e) + " is outside (0, 1]; give 1 for no damping");
  const double ln_e = std::log(e);
  return std::fabs(ln_e) / std::sqrt(kPi * kPi + ln_e * ln_e);
}

}  // namespace talus
