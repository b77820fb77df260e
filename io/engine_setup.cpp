#include "io/engine_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "io/scene_parser.hpp"
#include "io/scene_schema.hpp"

namespace talus::io {

namespace {

std::string short_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}

// The mass the automatic time step is scaled by, and its name in the reason.
std::pair<double, std::string> time_step_mass(const Scene& scene, const ::talus::SceneDescription& engine) {
  std::vector<double> masses;
  masses.reserve(engine.grains.size());
  for (const auto& g : engine.grains) masses.push_back(g.mass);
  std::sort(masses.begin(), masses.end());
  switch (scene.simulation.dt_mass) {
    case TimeStepMass::Mean: {
      double sum = 0;
      for (const double m : masses) sum += m;
      return {sum / static_cast<double>(masses.size()), "m_mean"};
    }
    case TimeStepMass::Percentile: {
      // Nearest rank: the smallest mass with at least p % of the grains at or below it.
      const double p = scene.simulation.dt_mass_percentile;
      const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(masses.size())));
      return {masses[std::clamp<std::size_t>(rank, 1, masses.size()) - 1], "m_p" + short_number(p)};
    }
    case TimeStepMass::Lightest:
      break;
  }
  return {masses.front(), "m_min"};
}

}  // namespace

::talus::Material engine_material(const Material& m) {
  ::talus::Material out;
  out.normal_stiffness = m.normal_stiffness;
  out.tangential_stiffness = m.tangential_stiffness;
  out.damping_ratio = damping_ratio_of(m);
  out.friction = m.friction;
  return out;
}

::talus::SceneDescription engine_scene(const Scene& scene, const BuiltScene& built) {
  ::talus::SceneDescription d;
  d.shapes = built.shapes;
  for (const BuiltGrain& g : built.grains) {
    GrainDescription e;
    e.shape_id = g.shape;
    e.position = g.position;
    e.velocity = g.velocity;
    e.angular_velocity = g.angular_velocity;
    e.orientation = g.orientation;
    e.mass = g.mass;
    e.principal_inertia = g.principal_inertia;
    e.material_id = g.material;
    d.grains.push_back(e);
  }
  for (const Material& m : scene.materials) d.materials.push_back(engine_material(m));
  const auto add_wall = [&](const Wall& w) {
    WallDescription e;
    e.kind = w.type == WallType::Cylinder ? WallKind::Cylinder
             : w.type == WallType::Mesh   ? WallKind::Mesh
                                          : WallKind::Plane;
    if (w.type == WallType::Mesh) {
      for (const Vector3& v : w.vertices) e.mesh_vertices.push_back(w.placed_vertex(v));
      for (const Vector3& t : w.triangles)
        e.mesh_triangles.push_back({static_cast<int>(t[0]), static_cast<int>(t[1]), static_cast<int>(t[2])});
      e.sphero_radius = w.sphero_radius;
    }
    e.point = w.point;
    e.normal = w.type == WallType::Cylinder ? w.axis : w.normal;  // a mesh: unused, the default
    e.radius = w.radius;
    e.length = w.length;
    e.inside = w.inside;
    if (w.moves()) {
      e.velocity = w.velocity;
      e.angular_velocity = w.angular_velocity;
      e.pivot = w.pivot;
      e.motion_start = w.motion_start;
      e.motion_stop = w.motion_stop.value_or(0.0);
      if (w.schedule)
        for (std::size_t k = 0; k < w.schedule->size(); ++k) {
          WallSegmentDescription seg;
          seg.start = (*w.schedule)[k][0];
          seg.stop = (*w.schedule)[k][1];
          if (w.schedule_velocity) seg.velocity = (*w.schedule_velocity)[k];
          if (w.schedule_angular_velocity) seg.angular_velocity = (*w.schedule_angular_velocity)[k];
          e.schedule.push_back(seg);
        }
    }
    e.material = engine_material(scene.materials[scene.material_index(w.material)]);
    d.walls.push_back(e);
  };
  for (const Wall& w : all_walls(scene, built)) add_wall(w);
  d.gravity = scene.gravity;
  if (scene.domain.lo) d.domain_lo = *scene.domain.lo;
  if (scene.domain.hi) d.domain_hi = *scene.domain.hi;
  for (const std::string& axis : scene.domain.periodic) d.periodic[static_cast<std::size_t>(axis[0] - 'x')] = true;
  d.skin = scene.simulation.skin.value_or(0.0);
  return d;
}

std::vector<Wall> all_walls(const Scene& scene, const BuiltScene& built) {
  std::vector<Wall> walls = scene.walls;
  walls.insert(walls.end(), built.walls.begin(), built.walls.end());
  return walls;
}

::talus::SimulationSettings engine_settings(const Scene& scene, const BuiltScene& built) {
  ::talus::SimulationSettings s;
  s.time_step = built.time_step.dt;
  s.time_step_safety = scene.simulation.safety_factor;
  s.pairs_per_grain = static_cast<int>(scene.simulation.pairs_per_grain.value_or(0));
  s.feature_pairs_per_grain = static_cast<int>(scene.simulation.feature_pairs_per_grain);
  s.track_energy = scene.simulation.energy_bookkeeping;
  // Where walls move the loads are always recorded: the watchdog counts the walls' work from them.
  const std::vector<Wall> walls = all_walls(scene, built);
  s.record_wall_loads = any_wall_moves(walls) || scene.output.records_wall_loads(walls);
  return s;
}

void choose_time_step(const Scene& scene, BuiltScene& built) {
  // Time step: from the lightest grain (or the mass dt_mass names) and the
  // stiffest material in use; the explicit scheme's limit is the lightest
  // grain's whatever the rule. The engine's own checks (core's
  // validate_scene) back the scene's: one that only they catch is still the
  // scene's error, not a crash.
  const ::talus::SceneDescription engine = engine_scene(scene, built);
  TimeStepBounds bounds;
  try {
    bounds = time_step_bounds(engine);
  } catch (const std::invalid_argument& error) {
    throw SceneError({scene.source + ": " + error.what()});
  }
  TimeStepChoice& t = built.time_step;
  t.lightest_mass = bounds.lightest_mass;
  t.stiffest = bounds.stiffest;
  t.time_scale = bounds.time_scale;
  t.stability_limit = bounds.stability_limit;
  t.impact = bounds.impact;
  const auto scale_of = [&](double mass, const std::string& name) {
    return "sqrt(" + name + " / Kn_max) = sqrt(" + short_number(mass) + " kg / " + short_number(t.stiffest) +
           " N/m) = " + short_number(std::sqrt(mass / t.stiffest)) + " s";
  };
  const std::string scale_text = scale_of(t.lightest_mass, "m_min");
  if (scene.simulation.dt) {
    t.dt = *scene.simulation.dt;
    const double ratio = t.dt / t.time_scale;
    if (ratio > kMaxSafetyFactor)
      throw SceneError({scene.place_of("simulation.dt") + ": simulation.dt: unsafe time step: dt = " +
                        schema::format_real(t.dt) +
                        " s is " + short_number(ratio) + " x " + scale_text + "; at most " +
                        short_number(kMaxSafetyFactor) + " x is accepted (dt <= " +
                        short_number(kMaxSafetyFactor * t.time_scale) +
                        " s): lower dt to at most that or write dt = \"auto\""});
    t.reason = "explicit: " + short_number(ratio) + " x " + scale_text;
    if (t.impact.refuses(t.dt))
      throw SceneError({scene.place_of("simulation.dt") + ": simulation.dt: dt = " + schema::format_real(t.dt) +
                        " s would let the fastest impact carry a grain's core through a contact (" +
                        t.impact.describe() + "; one step adds up to speed x dt): lower dt to at most " +
                        short_number(t.impact.time_step_limit) + " s or write dt = \"auto\""});
  } else {
    const auto [mass, name] = time_step_mass(scene, engine);
    const std::string rule_text = scale_of(mass, name);
    t.dt = scene.simulation.safety_factor * std::sqrt(mass / t.stiffest);
    t.reason = "auto: safety_factor " + short_number(scene.simulation.safety_factor) + " x " + rule_text;
    if (t.impact.refuses(t.dt)) {
      t.dt = t.impact.time_step_limit;
      t.reason = "auto: the fastest impact's limit (depth + speed x dt within the sphero-radius), below " +
                 short_number(scene.simulation.safety_factor) + " x " + rule_text;
    }
  }
  if (t.dt > t.stability_limit) {
    const bool by_rule = !scene.simulation.dt && scene.simulation.dt_mass != TimeStepMass::Lightest;
    const std::string key = scene.simulation.dt ? "simulation.dt" : by_rule ? "simulation.dt_mass" : "simulation.safety_factor";
    throw SceneError({scene.place_of(key) + ": " + key + ": unsafe time step: dt = " + schema::format_real(t.dt) +
                      " s exceeds the explicit scheme's limit " + short_number(t.stability_limit) +
                      " s for the stiffest contact on the lightest grain: " +
                      (scene.simulation.dt ? "lower dt below that or write dt = \"auto\""
                       : by_rule           ? "lower safety_factor, or scale dt by a lighter mass (dt_mass = "
                                             "\"lightest\", or a lower dt_mass_percentile)"
                                           : "lower safety_factor")});
  }
}

namespace {

// Each period must hold 3 cells of the largest cutoff (2 r_max + skin), so
// that no grain meets its own image (kernels/periodic_box.hpp); the grains
// and the skin are known once the scene is built.
void check_periods(const Scene& scene, const BuiltScene& built) {
  if (scene.domain.periodic.empty() || !scene.domain.lo || !scene.domain.hi) return;
  double r_max = 0.0;
  for (const core::Shape& s : built.shapes) r_max = std::max(r_max, core::bounding_radius(s));
  const double least = 3.0 * (2.0 * r_max + scene.simulation.skin.value_or(core::default_skin(built.shapes)));
  for (const std::string& axis : scene.domain.periodic) {
    const std::size_t a = static_cast<std::size_t>(axis[0] - 'x');
    const double period = (*scene.domain.hi)[a] - (*scene.domain.lo)[a];
    if (!(period >= least))
      throw SceneError({scene.place_of("domain.periodic") + ": domain.periodic: the period along " + axis + " (" +
                        schema::format_real(period) + " m) must be at least 3 x (the largest bounding diameter "
                        "plus the skin) = " + short_number(least) +
                        " m, so that no grain meets its own image: widen domain.lo/hi along " + axis});
  }
}

}  // namespace

BuiltScene prepare_scene(Scene& scene) {
  BuiltScene built = build_scene(scene);
  check_periods(scene, built);
  choose_time_step(scene, built);
  return built;
}

}  // namespace talus::io
