#include "core/impact_bound.hpp"

#include "core/scene_description.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace talus {

namespace {

double norm3(const Array3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// Heaviest grain and smallest sphero-radius of each material in use.
struct MaterialExtremes {
  double heaviest = 0;
  double thinnest = std::numeric_limits<double>::infinity();
  bool used = false;
};

double fastest_start(const SceneDescription& scene) {
  double v = 0;
  for (const auto& g : scene.grains)
    v = std::max(v, norm3(g.velocity) + norm3(g.angular_velocity) * core::bounding_radius(scene.shapes[g.shape_id]));
  return v;
}

// Height of the domain along gravity: the longest free fall inside it.
double fall_height(const SceneDescription& scene) {
  const double g = norm3(scene.gravity);
  if (g == 0) return 0;
  double h = 0;
  for (int a = 0; a < 3; ++a) h += std::fabs(scene.gravity[a] / g) * (scene.domain_hi[a] - scene.domain_lo[a]);
  return h;
}

// The fastest a moving wall's surface goes inside the domain.
double fastest_wall(const SceneDescription& scene) {
  double fastest = 0;
  for (const auto& w : scene.walls) {
    if (!w.moves()) continue;
    double reach = 0;  // farthest domain corner from the pivot (it travels: a bound over the run's start)
    for (int corner = 0; corner < 8; ++corner) {
      double d2 = 0;
      for (int a = 0; a < 3; ++a) {
        const double x = (corner >> a & 1) ? scene.domain_hi[a] : scene.domain_lo[a];
        d2 += (x - w.pivot[a]) * (x - w.pivot[a]);
      }
      reach = std::max(reach, std::sqrt(d2));
    }
    for (const WallSegmentDescription& seg : w.motion_segments())
      fastest = std::max(fastest, norm3(seg.velocity) + norm3(seg.angular_velocity) * reach);
  }
  return fastest;
}

}  // namespace

ImpactBound impact_bound(const SceneDescription& scene) {
  std::vector<MaterialExtremes> by_material(scene.materials.size());
  for (const auto& g : scene.grains) {
    MaterialExtremes& m = by_material[g.material_id];
    m.used = true;
    m.heaviest = std::max(m.heaviest, g.mass);
    m.thinnest = std::min(m.thinnest, scene.shapes[g.shape_id].sphero_radius);
  }
  ImpactBound out;
  out.speed = fastest_start(scene) + std::sqrt(2 * norm3(scene.gravity) * fall_height(scene)) + fastest_wall(scene);
  // The worst contact law: the largest depth / sphero-radius ratio.
  double worst = -1;
  const auto consider = [&](double depth, double radius, double k, double mass, bool wall) {
    const double ratio = depth / radius;
    if (ratio <= worst) return;
    worst = ratio;
    out.depth = depth;
    out.sphero_radius = radius;
    out.stiffness = k;
    out.mass = mass;
    out.wall = wall;
  };
  for (std::size_t a = 0; a < by_material.size(); ++a) {
    if (!by_material[a].used) continue;
    const MaterialExtremes& ma = by_material[a];
    for (const auto& w : scene.walls) {
      const double k = combine_wall_grain(w.material, scene.materials[a]).normal_stiffness;
      consider(out.speed * std::sqrt(ma.heaviest / k), ma.thinnest, k, ma.heaviest, true);
    }
    for (std::size_t b = a; b < by_material.size(); ++b) {
      if (!by_material[b].used) continue;
      const MaterialExtremes& mb = by_material[b];
      const double k = combine_grain_grain(scene.materials[a], scene.materials[b]).normal_stiffness;
      const double reduced = ma.heaviest * mb.heaviest / (ma.heaviest + mb.heaviest);
      consider(2 * out.speed * std::sqrt(reduced / k), ma.thinnest + mb.thinnest, k, reduced, false);
    }
  }
  if (out.speed == 0 || worst < 0)  // nothing moves, or nothing to touch
    out.time_step_limit = std::numeric_limits<double>::infinity();
  else
    out.time_step_limit = std::max(0.0, (out.sphero_radius - out.depth) / out.speed);
  return out;
}

}  // namespace talus
