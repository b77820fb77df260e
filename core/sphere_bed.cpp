#include "core/sphere_bed.hpp"

#include <random>
#include <stdexcept>

namespace talus {

SceneDescription make_poured_sphere_bed(const SphereBedSpec& spec) {
  if (spec.grain_count <= 0 || spec.grains_across <= 0)
    throw std::invalid_argument("sphere bed: grain_count and grains_across must be > 0");
  if (!(spec.diameter > 0) || !(spec.density > 0)) throw std::invalid_argument("sphere bed: diameter and density must be > 0");
  if (!(spec.jitter >= 0) || !(spec.spacing >= 1 + 2 * spec.jitter))
    throw std::invalid_argument("sphere bed: spacing must be >= 1 + 2 jitter so that no two grains start overlapping");
  const double d = spec.diameter, r = 0.5 * d, a = spec.spacing * d;
  const int per_layer = spec.grains_across * spec.grains_across;
  const int layers = (spec.grain_count + per_layer - 1) / per_layer;
  const double width = spec.grains_across * a;

  SceneDescription scene;
  scene.materials = {spec.grain_material};
  scene.gravity = {0, 0, -9.81};
  scene.domain_lo = {-d, -d, -d};
  scene.domain_hi = {width + d, width + d, layers * a + 2 * d};
  scene.skin = 0.1 * d;
  const auto wall = [&](Array3 point, Array3 normal) {
    WallDescription w;
    w.point = point;
    w.normal = normal;
    w.material = spec.wall_material;
    return w;
  };
  scene.walls = {wall({0, 0, 0}, {0, 0, 1}), wall({0, 0, 0}, {1, 0, 0}), wall({width, 0, 0}, {-1, 0, 0}),
                 wall({0, 0, 0}, {0, 1, 0}), wall({0, width, 0}, {0, -1, 0})};

  std::mt19937_64 rng(spec.seed);
  std::uniform_real_distribution<double> offset(-spec.jitter * d, spec.jitter * d);
  scene.grains.reserve(spec.grain_count);
  for (int n = 0; n < spec.grain_count; ++n) {
    const int layer = n / per_layer, in_layer = n % per_layer;
    const int ix = in_layer % spec.grains_across, iy = in_layer / spec.grains_across;
    const Array3 centre{(ix + 0.5) * a + offset(rng), (iy + 0.5) * a + offset(rng), r + layer * a + (a - d) + offset(rng)};
    add_sphere(scene, centre, r, spec.density, 0);
  }
  return scene;
}

}  // namespace talus
