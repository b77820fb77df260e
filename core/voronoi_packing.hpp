#pragma once
// Voronoi packings of a prism (the paper's column): seed points in the prism,
// their Voronoi cells (voro++) clipped by the prism's walls, each cell eroded
// by r and dilated by r into a sphero-polyhedral grain, then a random
// fraction of the grains removed.
//
// Prism: the cross-section (x-y, centroid at the origin as CrossSection places
// it) extruded from z = 0 to z = height.
//
// Point process (jittered cubic lattice): the prism's bounding box is divided
// into cubes of edge d = cell_size, aligned to its minimum corner (x, y) and
// z = 0. Each cube gets one seed at corner + d (1/2 + jitter (u - 1/2)) per
// axis, u uniform in [0, 1); seeds outside the prism are dropped. The seed
// density is exactly 1/d^3, so a cell's mean volume is d^3 (mean size d), and
// jitter = 1 (default) spreads each seed over its whole cube. Cubes are
// visited z-major (k, then j, then i) and every cube draws its three u's
// whether kept or not.
//
// Randomness: one std::mt19937_64 seeded with `seed`; u = (draw >> 11) 2^-53
// and bounded integers by rejection, both portable across standard
// libraries. The same engine then draws the removed grains: exactly
// round(removal_fraction * n) of the n valid grains, by partial Fisher-Yates.
// Reproducibility: equal inputs give a bit-identical packing for any thread
// count (per-cell work lands in per-cell slots). Seed points and the removal
// choice are bit-identical on every IEEE platform; grain geometry and mass
// properties also go through libm (atan2, sin, tan) and Eigen's eigen-solver,
// so another compiler or libm may differ in the last bits.
#include "core/cross_section.hpp"
#include "core/mass_properties.hpp"
#include "core/shape.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <string>
#include <vector>

namespace talus::core {

struct PackingParams {
  CrossSection section = CrossSection::square(0.05);
  double height = 0.10;            // H, m
  double cell_size = 0.002;        // d, m (seed density 1/d^3)
  double sphero_ratio = 0.1;       // r = sphero_ratio * d
  double removal_fraction = 0.2;   // fraction of valid grains removed
  double jitter = 1.0;             // seed spread within its lattice cube, (0, 1]
  std::uint64_t seed = 1;
};

// Throws std::invalid_argument naming the bad field.
void validate(const PackingParams& params);

struct RawCell {
  int id = 0;                 // seed index
  Eigen::Vector3d seed;       // seed point (world)
  Shape cell;                 // clipped Voronoi cell, world coordinates, r = 0
  double volume = 0.0;        // voro++'s cell volume
};

// The clipped Voronoi cells of the prism (no erosion, no removal). Cells that
// voro++ gives but that fail Shape validation are left out and listed in
// `invalid` with the reason.
struct Tessellation {
  std::vector<Eigen::Vector3d> seeds;
  std::vector<RawCell> cells;
  std::vector<std::pair<int, std::string>> invalid;
  double prism_volume = 0.0;
};
Tessellation tessellate_prism(const PackingParams& params);

struct Grain {
  int cell_id = 0;
  Shape shape;                     // body frame (origin centre of mass, principal axes)
  Eigen::Vector3d position;        // world centre of mass
  Eigen::Quaterniond orientation;  // body -> world, (w, x, y, z)
  MassProperties mass;             // unit density, body frame
};

struct RejectedCell {
  int cell_id = 0;
  double cell_volume = 0.0;
  std::string reason;
};

struct Packing {
  PackingParams params;
  std::vector<Grain> grains;          // kept grains, ascending cell_id
  std::vector<RejectedCell> rejected; // cells that gave no valid grain
  int cell_count = 0;                 // seeds in the prism
  int removed_count = 0;              // valid grains removed at random
  double prism_volume = 0.0;
  double cell_volume_sum = 0.0;       // raw cells (should equal prism_volume)
};

Packing generate_voronoi_packing(const PackingParams& params);

}  // namespace talus::core
