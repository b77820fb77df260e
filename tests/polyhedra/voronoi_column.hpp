#pragma once
// The reduced column of the polyhedral and stability suites: a 1 cm x 1 cm
// x 1.2 cm Voronoi column of d = 2 mm cells (about 120 grains, r = 0.1 d,
// 20 % removed) on the base, Kn = 1e3 rho g d^2, at dt = 0.035
// sqrt(m_mean / Kn), optionally moved rigidly by `offset` (grains, base and
// domain together).
#include "tests/polyhedra/polyhedra_helpers.hpp"

#include "core/voronoi_packing.hpp"

namespace talus::test {

constexpr double kColumnCell = 0.002, kGravity = 9.81;

struct Column {
  SceneDescription scene;
  SimulationSettings settings;
};

inline Column make_column(std::uint64_t seed, double height = 0.012, const Eigen::Vector3d& offset = {0, 0, 0}) {
  core::PackingParams params;
  params.section = core::CrossSection::square(0.01);
  params.height = height;
  params.cell_size = kColumnCell;
  params.seed = seed;
  const core::Packing packing = core::generate_voronoi_packing(params);
  Column c;
  c.scene = open_scene({0, 0, -kGravity}, 0.05);
  c.scene.domain_lo[2] = -0.005;
  const double kn = 1e3 * kDensity * kGravity * kColumnCell * kColumnCell;
  const Material m = make_material(kn, 0.5 * kn, 0.2, 0.4);
  c.scene.materials = {m};
  c.scene.walls = {base_wall(m)};
  c.scene.skin = 0.1 * kColumnCell;
  add_voronoi_packing(c.scene, packing, kDensity);
  double m_mean = 0;
  for (const auto& g : c.scene.grains) m_mean += g.mass;
  m_mean /= static_cast<double>(c.scene.grains.size());
  c.settings.time_step = 0.035 * std::sqrt(m_mean / kn);
  for (int a = 0; a < 3; ++a) {
    c.scene.domain_lo[a] += offset[a];
    c.scene.domain_hi[a] += offset[a];
    c.scene.walls[0].point[a] += offset[a];
  }
  for (int i = 0; i < static_cast<int>(c.scene.grains.size()); ++i) translate(c.scene, i, offset);
  return c;
}

}  // namespace talus::test
