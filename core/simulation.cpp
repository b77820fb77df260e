#include "core/simulation.hpp"

#include "core/family_steps.hpp"
#include "core/polyhedral_grains.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace talus {

namespace {

Vec3 to_vec(const Array3& a) { return {a[0], a[1], a[2]}; }
Array3 to_array(const Vec3& v) { return {v.x, v.y, v.z}; }

bool frictional(const Material& m) { return m.friction > 0 && m.tangential_stiffness > 0; }
bool damped(const Material& m) { return m.damping_ratio > 0; }

// One stability bound per contact law the scene can form.
double critical_step(double k, double m_red, double zeta) {
  return 2 * (std::sqrt(1 + zeta * zeta) - zeta) / std::sqrt(k / m_red);
}

// time_step_bounds of a validated scene.
TimeStepBounds bounds_of(const SceneDescription& scene) {
  TimeStepBounds t;
  t.lightest_mass = lightest_mass(scene);
  for (const auto& m : scene.materials) t.stiffest = std::max(t.stiffest, m.normal_stiffness);
  for (const auto& w : scene.walls) t.stiffest = std::max(t.stiffest, w.material.normal_stiffness);
  t.time_scale = std::sqrt(t.lightest_mass / t.stiffest);
  t.stability_limit = INFINITY;
  for (const auto& a : scene.materials)
    for (const auto& b : scene.materials) {
      const PairLaw law = combine_grain_grain(a, b);
      t.stability_limit =
          std::min(t.stability_limit, critical_step(law.normal_stiffness, 0.5 * t.lightest_mass, law.damping_ratio));
    }
  for (const auto& w : scene.walls)
    for (const auto& a : scene.materials) {
      const PairLaw law = combine_wall_grain(w.material, a);
      t.stability_limit =
          std::min(t.stability_limit, critical_step(law.normal_stiffness, t.lightest_mass, law.damping_ratio));
    }
  t.impact = impact_bound(scene);
  return t;
}

// The time step the settings ask for, checked against the scene's limits:
// the explicit scheme's and the fastest impact's (ImpactBound::refuses).
double chosen_time_step(const SimulationSettings& settings, const TimeStepBounds& bounds) {
  const double limit = bounds.stability_limit;
  const ImpactBound& impact = bounds.impact;
  const double automatic = settings.time_step_safety * bounds.time_scale;
  std::ostringstream why;
  if (settings.time_step > 0 && std::isfinite(settings.time_step)) {
    if (settings.time_step > limit) {
      why << "time step " << settings.time_step << " s is above the stability limit " << limit
          << " s of the scene's stiffest and lightest contact; give at most that, or time_step = 0 for the automatic "
          << automatic << " s";
      throw std::invalid_argument(why.str());
    }
    if (impact.refuses(settings.time_step)) {
      why << "time step " << settings.time_step << " s would let the fastest impact carry a grain's core through a "
          << "contact (" << impact.describe() << "; one step may add speed x dt): give at most "
          << impact.time_step_limit << " s, or time_step = 0 for the automatic step";
      throw std::invalid_argument(why.str());
    }
    return settings.time_step;
  }
  if (settings.time_step == 0) {
    if (!(settings.time_step_safety > 0))
      throw std::invalid_argument("time_step_safety must be > 0 for the automatic time step");
    if (automatic > limit) {
      why << "time_step_safety " << settings.time_step_safety << " gives dt " << automatic
          << " s, above the stability limit " << limit << " s; lower the safety factor";
      throw std::invalid_argument(why.str());
    }
    return impact.refuses(automatic) ? impact.time_step_limit : automatic;
  }
  throw std::invalid_argument("time_step must be finite and > 0, or 0 for the automatic time step (the stability limit "
                              "of this scene is " + std::to_string(limit) + " s)");
}

}  // namespace

ResolvedPhysics resolve_physics(const SceneDescription& scene, const SimulationSettings& settings) {
  ResolvedPhysics p;
  for (const auto& m : scene.materials) {
    p.friction = p.friction || frictional(m);
    p.damping = p.damping || damped(m);
  }
  for (const auto& w : scene.walls) {
    p.friction = p.friction || frictional(w.material);
    p.damping = p.damping || damped(w.material);
  }
  p.walls = !scene.walls.empty();
  p.track_energy = settings.track_energy;
  p.polyhedra = !core::all_spheres(scene.shapes);
  return p;
}

GrainState make_grain_state(const SceneDescription& scene) {
  std::vector<double> bounding(scene.shapes.size());
  for (std::size_t s = 0; s < scene.shapes.size(); ++s) bounding[s] = core::bounding_radius(scene.shapes[s]);
  const int n = static_cast<int>(scene.grains.size());
  GrainState s(n);
  auto position = Kokkos::create_mirror_view(s.position);
  auto orientation = Kokkos::create_mirror_view(s.orientation);
  auto velocity = Kokkos::create_mirror_view(s.velocity);
  auto angular_velocity = Kokkos::create_mirror_view(s.angular_velocity);
  auto mass = Kokkos::create_mirror_view(s.mass);
  auto inertia = Kokkos::create_mirror_view(s.principal_inertia);
  auto radius = Kokkos::create_mirror_view(s.bounding_radius);
  auto shape = Kokkos::create_mirror_view(s.shape_id);
  auto material = Kokkos::create_mirror_view(s.material_id);
  for (int i = 0; i < n; ++i) {
    const auto& g = scene.grains[i];
    const Quat q = normalized(Quat{g.orientation[0], g.orientation[1], g.orientation[2], g.orientation[3]});
    position(i) = to_vec(g.position);
    orientation(i) = q;
    velocity(i) = to_vec(g.velocity);
    angular_velocity(i) = rotate_inverse(q, to_vec(g.angular_velocity));
    mass(i) = g.mass;
    inertia(i) = to_vec(g.principal_inertia);
    radius(i) = bounding[g.shape_id];
    shape(i) = g.shape_id;
    material(i) = g.material_id;
  }
  Kokkos::deep_copy(s.position, position);
  Kokkos::deep_copy(s.orientation, orientation);
  Kokkos::deep_copy(s.velocity, velocity);
  Kokkos::deep_copy(s.angular_velocity, angular_velocity);
  Kokkos::deep_copy(s.mass, mass);
  Kokkos::deep_copy(s.principal_inertia, inertia);
  Kokkos::deep_copy(s.bounding_radius, radius);
  Kokkos::deep_copy(s.shape_id, shape);
  Kokkos::deep_copy(s.material_id, material);
  return s;
}

TimeStepBounds time_step_bounds(const SceneDescription& scene) {
  validate_scene(scene);
  return bounds_of(scene);
}

BuiltStep make_step_engine(const SceneDescription& scene, const SimulationSettings& settings) {
  validate_scene(scene);
  if (settings.pairs_per_grain < 0) throw std::invalid_argument("pairs_per_grain must be > 0 (0 selects the default)");
  if (!(settings.feature_pairs_per_grain > 0)) throw std::invalid_argument("feature_pairs_per_grain must be > 0");
  BuiltStep out;
  out.physics = resolve_physics(scene, settings);
  const TimeStepBounds bounds = bounds_of(scene);
  out.stability_limit = bounds.stability_limit;
  out.time_step = chosen_time_step(settings, bounds);

  const long n = static_cast<long>(scene.grains.size());
  const int pairs_per_grain =
      settings.pairs_per_grain > 0 ? settings.pairs_per_grain : core::default_pairs_per_grain(scene.shapes);
  const long pair_capacity = static_cast<long>(pairs_per_grain) * n;
  const long feature_capacity = static_cast<long>(settings.feature_pairs_per_grain) * n;
  if (pair_capacity > (1L << 31) - 2 || (out.physics.polyhedra && feature_capacity > (1L << 31) - 2))
    throw std::invalid_argument("pairs_per_grain or feature_pairs_per_grain x grains exceeds 2^31 slots");

  StepInputs in;
  in.switches = {out.physics.friction, out.physics.damping, out.physics.walls, out.physics.track_energy};
  std::vector<Material> wall_materials;
  bool walls_move = false;
  for (const auto& w : scene.walls) walls_move = walls_move || w.moves();
  for (const auto& w : scene.walls) {
    RigidWall rigid;
    rigid.shape = w.kind == WallKind::Cylinder ? WallShape::Cylinder
                  : w.kind == WallKind::Mesh   ? WallShape::Mesh
                                               : WallShape::Plane;
    if (w.kind == WallKind::Mesh) {
      MeshWallInput mesh;
      mesh.wall = static_cast<int>(in.walls.size());
      mesh.sphero_radius = w.sphero_radius;
      mesh.point = to_vec(w.point);
      for (const Array3& v : w.mesh_vertices) mesh.vertices.push_back(to_vec(v));
      mesh.triangles = w.mesh_triangles;
      in.step.meshes.push_back(std::move(mesh));
    }
    rigid.point = to_vec(w.point);
    const Vec3 normal = to_vec(w.normal);
    rigid.normal = normal / norm(normal);
    rigid.radius = w.radius;
    rigid.length = w.length;
    rigid.inside = w.inside;
    in.walls.push_back(rigid);
    wall_materials.push_back(w.material);
    if (!walls_move) continue;
    // The pivot is a point of the wall: each segment's is the last one's,
    // carried by its translation (a rotation about it leaves it in place).
    WallMotion motion;
    Vec3 pivot = to_vec(w.pivot);
    for (const WallSegmentDescription& s : w.motion_segments()) {
      WallMotionSegment seg;
      seg.start = s.start;
      seg.stop = s.stop;
      seg.velocity = to_vec(s.velocity);
      seg.angular_velocity = to_vec(s.angular_velocity);
      seg.pivot = pivot;
      motion.push_back(seg);
      if (std::isfinite(seg.stop)) pivot = pivot + (seg.stop - seg.start) * seg.velocity;
    }
    in.step.wall_motions.push_back(motion);
  }
  in.table = MaterialTable(scene.materials, wall_materials);
  in.state = make_grain_state(scene);
  in.step.dt = out.time_step;
  in.step.skin = scene.skin > 0 ? scene.skin : core::default_skin(scene.shapes);
  in.step.gravity = to_vec(scene.gravity);
  in.step.domain_lo = to_vec(scene.domain_lo);
  in.step.domain_hi = to_vec(scene.domain_hi);
  for (int a = 0; a < 3; ++a) in.step.periodic[a] = scene.periodic[a];
  in.step.pair_capacity = static_cast<int>(pair_capacity);
  in.step.record_wall_loads = settings.record_wall_loads;

  if (!out.physics.polyhedra) {
    out.engine = make_sphere_step(std::move(in));
    return out;
  }
  PolyhedralSetup setup;
  setup.shapes = make_shape_table(scene);
  setup.feature_pair_capacity = static_cast<int>(feature_capacity);
  setup.springs_per_pair = settings.springs_per_pair;
  setup.margin = in.step.skin;
  setup.skip_by_clearance = settings.skip_by_clearance;
  setup.parallelism = settings.parallelism;
  out.engine = make_polyhedral_step(std::move(in), setup);
  return out;
}

namespace {
const SimulationSettings& checked_loop_settings(const SimulationSettings& settings) {
  if (!(settings.rest_check_interval > 0)) throw std::invalid_argument("rest_check_interval must be > 0");
  return settings;
}
}  // namespace

// The loop's own settings are checked before the step is built.
Simulation::Simulation(const SceneDescription& scene, const SimulationSettings& settings)
    : settings_(checked_loop_settings(settings)), step_(make_step_engine(scene, settings)) {}

Simulation::~Simulation() = default;

std::string Simulation::physics_name() const { return step_.engine->physics_name(); }
long Simulation::pair_list_rebuilds() const { return step_.engine->rebuild_count(); }
int Simulation::candidate_pairs() const { return step_.engine->pair_count(); }

void Simulation::run_steps(long steps, const std::vector<AnalysisHook>& hooks) {
  if (steps < 0) throw std::invalid_argument("run_steps: step count must be >= 0");
  for (const auto& h : hooks)
    if (h.every_steps <= 0 || !h.call) throw std::invalid_argument("analysis hook needs every_steps > 0 and a callback");
  long left = steps;
  while (left > 0) {
    long chunk = left;
    for (const auto& h : hooks) chunk = std::min(chunk, h.every_steps - steps_ % h.every_steps);
    step_.engine->advance(chunk);
    steps_ += chunk;
    left -= chunk;
    for (const auto& h : hooks)
      if (steps_ % h.every_steps == 0) h.call(*this);
  }
}

void Simulation::run_for(double duration, const std::vector<AnalysisHook>& hooks) {
  if (!(duration >= 0)) throw std::invalid_argument("run_for: duration must be >= 0");
  run_steps(std::llround(duration / step_.time_step), hooks);
}

bool Simulation::run_until_rest(double kinetic_threshold, double max_duration, const std::vector<AnalysisHook>& hooks) {
  if (!(kinetic_threshold > 0)) throw std::invalid_argument("run_until_rest: kinetic energy threshold must be > 0");
  if (!(max_duration >= 0)) throw std::invalid_argument("run_until_rest: max_duration must be >= 0");
  const long end = steps_ + std::llround(max_duration / step_.time_step);
  while (steps_ < end) {
    run_steps(std::min(settings_.rest_check_interval, end - steps_), hooks);
    EnergyReport r;
    measure_grain_energy(step_.engine->state(), {0, 0, 0}, r);
    if (r.kinetic() < kinetic_threshold) return true;
  }
  return false;
}

EnergyReport Simulation::energy() const { return step_.engine->energy(); }

std::vector<GrainDescription> Simulation::grains() const {
  const GrainState& s = step_.engine->state();
  auto position = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.position);
  auto orientation = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.orientation);
  auto velocity = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.velocity);
  auto angular_velocity = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.angular_velocity);
  auto mass = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.mass);
  auto inertia = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.principal_inertia);
  auto shape = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.shape_id);
  auto material = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.material_id);
  std::vector<GrainDescription> out(s.count);
  for (int i = 0; i < s.count; ++i) {
    auto& g = out[i];
    const Quat q = orientation(i);
    g.shape_id = shape(i);
    g.position = to_array(position(i));
    g.velocity = to_array(velocity(i));
    g.angular_velocity = to_array(rotate(q, angular_velocity(i)));
    g.orientation = {q.w, q.x, q.y, q.z};
    g.mass = mass(i);
    g.principal_inertia = to_array(inertia(i));
    g.material_id = material(i);
  }
  return out;
}

}  // namespace talus
