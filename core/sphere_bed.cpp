#include "core/sphere_bed.hpp"

#include <stdexcept>

#include "core/sphere_lattice.hpp"

namespace talus {

SceneDescription make_poured_sphere_bed(const SphereBedSpec& spec) {
  if (!(spec.density > 0)) throw std::invalid_argument("sphere bed: density must be > 0");
  core::SphereLattice lattice;
  lattice.count = spec.grain_count;
  lattice.across = spec.grains_across;
  lattice.diameter = spec.diameter;
  lattice.spacing = spec.spacing;
  lattice.jitter = spec.jitter;
  lattice.seed = spec.seed;
  const std::vector<Array3> centres = core::sphere_lattice_centres(lattice);
  const double d = spec.diameter, width = lattice.width();

  SceneDescription scene;
  scene.materials = {spec.grain_material};
  scene.gravity = {0, 0, -9.81};
  scene.domain_lo = {-d, -d, -d};
  scene.domain_hi = {width + d, width + d, static_cast<double>(lattice.layers()) * lattice.site_spacing() + 2 * d};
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
  scene.grains.reserve(centres.size());
  for (const Array3& centre : centres) add_sphere(scene, centre, 0.5 * d, spec.density, 0);
  return scene;
}

}  // namespace talus
