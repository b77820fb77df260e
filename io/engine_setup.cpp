#include "io/engine_setup.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "io/scene_parser.hpp"
#include "io/scene_schema.hpp"

namespace talus::io {

namespace {

std::string short_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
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
    }
    e.material = engine_material(scene.materials[scene.material_index(w.material)]);
    d.walls.push_back(e);
  };
  for (const Wall& w : all_walls(scene, built)) add_wall(w);
  d.gravity = scene.gravity;
  if (scene.domain.lo) d.domain_lo = *scene.domain.lo;
  if (scene.domain.hi) d.domain_hi = *scene.domain.hi;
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
  // Time step: from the lightest grain and the stiffest material in use.
  const TimeStepBounds bounds = time_step_bounds(engine_scene(scene, built));
  TimeStepChoice& t = built.time_step;
  t.lightest_mass = bounds.lightest_mass;
  t.stiffest = bounds.stiffest;
  t.time_scale = bounds.time_scale;
  t.stability_limit = bounds.stability_limit;
  t.impact = bounds.impact;
  const std::string scale_text = "sqrt(m_min / Kn_max) = sqrt(" + short_number(t.lightest_mass) + " kg / " +
                                 short_number(t.stiffest) + " N/m) = " + short_number(t.time_scale) + " s";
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
    t.dt = scene.simulation.safety_factor * t.time_scale;
    t.reason = "auto: safety_factor " + short_number(scene.simulation.safety_factor) + " x " + scale_text;
    if (t.impact.refuses(t.dt)) {
      t.dt = t.impact.time_step_limit;
      t.reason = "auto: the fastest impact's limit (depth + speed x dt within the sphero-radius), below " +
                 short_number(scene.simulation.safety_factor) + " x " + scale_text;
    }
  }
  if (t.dt > t.stability_limit) {
    const std::string key = scene.simulation.dt ? "simulation.dt" : "simulation.safety_factor";
    throw SceneError({scene.place_of(key) + ": " + key + ": unsafe time step: dt = " + schema::format_real(t.dt) +
                      " s exceeds the explicit scheme's limit " + short_number(t.stability_limit) +
                      " s for the stiffest contact on the lightest grain: " +
                      (scene.simulation.dt ? "lower dt below that or write dt = \"auto\""
                                           : "lower safety_factor")});
  }
}

BuiltScene prepare_scene(Scene& scene) {
  BuiltScene built = build_scene(scene);
  choose_time_step(scene, built);
  return built;
}

}  // namespace talus::io
