#pragma once
// A bed of equal spheres poured into a square box: grains start on the
// jittered lattice of core/sphere_lattice.hpp above a base wall, inside four
// side walls, at rest. Used by the physics tests; scene files describe the
// same bed with a sphere_bed generator.
#include "core/simulation.hpp"

#include <cstdint>

namespace talus {

struct SphereBedSpec {
  int grain_count = 10000;
  int grains_across = 25;  // lattice sites along x and y
  double diameter = 2e-3;
  double density = 2650;
  double spacing = 1.1;  // lattice spacing / d
  double jitter = 0.05;  // largest random offset / d (per axis)
  Material grain_material;
  Material wall_material;
  std::uint64_t seed = 1;
};

SceneDescription make_poured_sphere_bed(const SphereBedSpec& spec);

}  // namespace talus
