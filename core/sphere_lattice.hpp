#pragma once
// The starting lattice of a poured bed of equal spheres: a simple-cubic
// lattice of `across` x `across` sites per layer, spacing `spacing` x d,
// layers filled in turn from the base up, each centre offset by up to
// `jitter` x d per axis (x, y, z of each sphere in turn, from one seeded
// generator), the lowest layer (spacing - 1) d above z = 0. Host-only (no
// Kokkos): the scene builder and core's poured bed both start from it.
#include <array>
#include <cstdint>
#include <vector>

namespace talus::core {

struct SphereLattice {
  std::int64_t count = 0;
  std::int64_t across = 1;
  double diameter = 0;
  double spacing = 1.1;
  double jitter = 0.05;
  std::uint64_t seed = 1;

  double site_spacing() const { return spacing * diameter; }
  // Side of the square the lattice stands in (the side walls' positions).
  double width() const { return static_cast<double>(across) * site_spacing(); }
  std::int64_t layers() const { return (count + across * across - 1) / (across * across); }
};

// Throws std::invalid_argument unless count, across, diameter > 0 and
// spacing >= 1 + 2 jitter (no two spheres start overlapping).
std::vector<std::array<double, 3>> sphere_lattice_centres(const SphereLattice& lattice);

}  // namespace talus::core
