#include "core/sphere_lattice.hpp"

#include <random>
#include <stdexcept>

namespace talus::core {

std::vector<std::array<double, 3>> sphere_lattice_centres(const SphereLattice& l) {
  if (l.count <= 0 || l.across <= 0) throw std::invalid_argument("sphere lattice: count and across must be > 0");
  if (!(l.diameter > 0)) throw std::invalid_argument("sphere lattice: the diameter must be > 0");
  if (!(l.jitter >= 0) || !(l.spacing >= 1 + 2 * l.jitter))
    throw std::invalid_argument("sphere lattice: spacing must be >= 1 + 2 jitter so that no two spheres start "
                                "overlapping");
  const double d = l.diameter, r = 0.5 * d, a = l.site_spacing();
  const std::int64_t per_layer = l.across * l.across;
  std::mt19937_64 rng(l.seed);
  std::uniform_real_distribution<double> offset(-l.jitter * d, l.jitter * d);
  std::vector<std::array<double, 3>> centres;
  centres.reserve(static_cast<std::size_t>(l.count));
  for (std::int64_t n = 0; n < l.count; ++n) {
    const std::int64_t layer = n / per_layer, in_layer = n % per_layer;
    const std::int64_t ix = in_layer % l.across, iy = in_layer / l.across;
    const double x = (static_cast<double>(ix) + 0.5) * a + offset(rng);
    const double y = (static_cast<double>(iy) + 0.5) * a + offset(rng);
    const double z = r + static_cast<double>(layer) * a + (a - d) + offset(rng);
    centres.push_back({x, y, z});
  }
  return centres;
}

}  // namespace talus::core
