#include "core/simulation.hpp"

#include <kernels/step_variants.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace talus {

GrainDescription make_sphere(const Array3& centre, double radius, double density, int material_id,
                             const Array3& velocity, const Array3& angular_velocity) {
  if (!(radius > 0)) throw std::invalid_argument("make_sphere: radius must be > 0");
  if (!(density > 0)) throw std::invalid_argument("make_sphere: density must be > 0");
  GrainDescription g;
  g.position = centre;
  g.velocity = velocity;
  g.angular_velocity = angular_velocity;
  g.mass = 4.0 / 3.0 * M_PI * radius * radius * radius * density;
  const double inertia = 0.4 * g.mass * radius * radius;
  g.principal_inertia = {inertia, inertia, inertia};
  g.bounding_radius = radius;
  g.material_id = material_id;
  return g;
}

namespace {

bool finite3(const Array3& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); }
Vec3 to_vec(const Array3& a) { return {a[0], a[1], a[2]}; }
Array3 to_array(const Vec3& v) { return {v.x, v.y, v.z}; }

void validate_scene(const SceneDescription& scene) {
  if (scene.grains.empty()) throw std::invalid_argument("scene has no grains");
  if (scene.materials.empty()) throw std::invalid_argument("scene has no grain material");
  for (std::size_t m = 0; m < scene.materials.size(); ++m)
    validate_material(scene.materials[m], "grain material " + std::to_string(m));
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const auto& wall = scene.walls[w];
    validate_material(wall.material, "wall " + std::to_string(w));
    const double len = std::sqrt(wall.normal[0] * wall.normal[0] + wall.normal[1] * wall.normal[1] +
                                 wall.normal[2] * wall.normal[2]);
    if (!(len > 0) || !finite3(wall.point))
      throw std::invalid_argument("wall " + std::to_string(w) + ": needs a finite point and a non-zero normal");
  }
  if (!finite3(scene.gravity)) throw std::invalid_argument("gravity must be finite");
  for (int a = 0; a < 3; ++a)
    if (!(scene.domain_hi[a] > scene.domain_lo[a]))
      throw std::invalid_argument("domain: upper corner must exceed the lower corner on every axis (set domain_lo/hi)");
  if (!(scene.skin >= 0)) throw std::invalid_argument("skin must be >= 0 (0 selects the default)");
  for (std::size_t i = 0; i < scene.grains.size(); ++i) {
    const auto& g = scene.grains[i];
    const std::string what = "grain " + std::to_string(i);
    if (!(g.mass > 0)) throw std::invalid_argument(what + ": mass must be > 0");
    if (!(g.bounding_radius > 0)) throw std::invalid_argument(what + ": bounding radius must be > 0");
    for (double I : g.principal_inertia)
      if (!(I > 0)) throw std::invalid_argument(what + ": principal inertia must be > 0");
    if (g.material_id < 0 || g.material_id >= static_cast<int>(scene.materials.size()))
      throw std::invalid_argument(what + ": material id " + std::to_string(g.material_id) + " is not one of the " +
                                  std::to_string(scene.materials.size()) + " materials");
    if (g.shape_id != 0)
      throw std::invalid_argument(what + ": shape id " + std::to_string(g.shape_id) +
                                  " is not a sphere; only the sphere family (shape 0) is implemented");
    const auto& q = g.orientation;
    const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(std::fabs(qn - 1) < 1e-6)) throw std::invalid_argument(what + ": orientation is not a unit quaternion");
    if (!finite3(g.position) || !finite3(g.velocity) || !finite3(g.angular_velocity))
      throw std::invalid_argument(what + ": position and velocities must be finite");
    for (int a = 0; a < 3; ++a)
      if (g.position[a] < scene.domain_lo[a] || g.position[a] > scene.domain_hi[a])
        throw std::invalid_argument(what + ": centre lies outside the domain; enlarge domain_lo/domain_hi");
  }
}

double lightest_mass(const SceneDescription& scene) {
  double m = scene.grains.front().mass;
  for (const auto& g : scene.grains) m = std::min(m, g.mass);
  return m;
}

// One stability bound per contact law the scene can form.
double critical_step(double k, double m_red, double zeta) {
  return 2 * (std::sqrt(1 + zeta * zeta) - zeta) / std::sqrt(k / m_red);
}

}  // namespace

GrainState make_grain_state(const std::vector<GrainDescription>& grains) {
  const int n = static_cast<int>(grains.size());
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
    const auto& g = grains[i];
    const Quat q = normalized(Quat{g.orientation[0], g.orientation[1], g.orientation[2], g.orientation[3]});
    position(i) = Vec3{g.position[0], g.position[1], g.position[2]};
    orientation(i) = q;
    velocity(i) = Vec3{g.velocity[0], g.velocity[1], g.velocity[2]};
    angular_velocity(i) = rotate_inverse(q, Vec3{g.angular_velocity[0], g.angular_velocity[1], g.angular_velocity[2]});
    mass(i) = g.mass;
    inertia(i) = Vec3{g.principal_inertia[0], g.principal_inertia[1], g.principal_inertia[2]};
    radius(i) = g.bounding_radius;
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

ResolvedPhysics resolve_physics(const SceneDescription& scene, const SimulationSettings& settings) {
  ResolvedPhysics p;
  auto frictional = [](const Material& m) { return m.friction > 0 && m.tangential_stiffness > 0; };
  auto damped = [](const Material& m) { return m.restitution < 1; };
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
  return p;
}

double contact_time_scale(const SceneDescription& scene) {
  double kn_max = 0;
  for (const auto& m : scene.materials) kn_max = std::max(kn_max, m.normal_stiffness);
  for (const auto& w : scene.walls) kn_max = std::max(kn_max, w.material.normal_stiffness);
  return std::sqrt(lightest_mass(scene) / kn_max);
}

double stability_limit(const SceneDescription& scene) {
  return stability_limit(scene.materials, scene.walls, lightest_mass(scene));
}

double stability_limit(const std::vector<Material>& materials, const std::vector<WallDescription>& walls,
                       double m_min) {
  double limit = INFINITY;
  for (const auto& a : materials)
    for (const auto& b : materials) {
      const PairLaw law = combine_grain_grain(a, b);
      limit = std::min(limit, critical_step(law.normal_stiffness, 0.5 * m_min, law.damping_ratio));
    }
  for (const auto& w : walls)
    for (const auto& a : materials) {
      const PairLaw law = combine_wall_grain(w.material, a);
      limit = std::min(limit, critical_step(law.normal_stiffness, m_min, law.damping_ratio));
    }
  return limit;
}

Simulation::Simulation(const SceneDescription& scene, const SimulationSettings& settings) : settings_(settings) {
  validate_scene(scene);
  if (!(settings.pairs_per_grain > 0)) throw std::invalid_argument("pairs_per_grain must be > 0");
  if (!(settings.rest_check_interval > 0)) throw std::invalid_argument("rest_check_interval must be > 0");
  physics_ = resolve_physics(scene, settings);
  stability_limit_ = talus::stability_limit(scene);
  const double automatic = settings.time_step_safety * contact_time_scale(scene);
  std::ostringstream why;
  if (settings.time_step > 0) {
    dt_ = settings.time_step;
    if (dt_ > stability_limit_) {
      why << "time step " << dt_ << " s is above the stability limit " << stability_limit_
          << " s of the scene's stiffest and lightest contact; give at most that, or time_step = 0 for the automatic "
          << automatic << " s";
      throw std::invalid_argument(why.str());
    }
  } else if (settings.time_step == 0) {
    if (!(settings.time_step_safety > 0))
      throw std::invalid_argument("time_step_safety must be > 0 for the automatic time step");
    dt_ = automatic;
    if (dt_ > stability_limit_) {
      why << "time_step_safety " << settings.time_step_safety << " gives dt " << dt_
          << " s, above the stability limit " << stability_limit_ << " s; lower the safety factor";
      throw std::invalid_argument(why.str());
    }
  } else {
    throw std::invalid_argument("time_step must be > 0, or 0 for the automatic time step");
  }

  const int n = static_cast<int>(scene.grains.size());
  GrainState s = make_grain_state(scene.grains);

  std::vector<PlaneWall> walls;
  std::vector<Material> wall_materials;
  for (const auto& w : scene.walls) {
    const Vec3 normal = to_vec(w.normal);
    walls.push_back({to_vec(w.point), normal / norm(normal)});
    wall_materials.push_back(w.material);
  }

  double r_max = 0;
  for (const auto& g : scene.grains) r_max = std::max(r_max, g.bounding_radius);
  StepSettings step;
  step.dt = dt_;
  step.skin = scene.skin > 0 ? scene.skin : 0.2 * r_max;
  step.gravity = to_vec(scene.gravity);
  step.domain_lo = to_vec(scene.domain_lo);
  step.domain_hi = to_vec(scene.domain_hi);
  const long capacity = static_cast<long>(settings.pairs_per_grain) * n;
  if (capacity > (1L << 31) - 1) throw std::invalid_argument("pairs_per_grain x grains exceeds 2^31 pair slots");
  step.pair_capacity = static_cast<int>(capacity);

  engine_ = make_step_variant<SphereFamily>(
      {physics_.friction, physics_.damping, physics_.walls, physics_.track_energy}, std::move(s), walls,
      MaterialTable(scene.materials, wall_materials), step);
}

Simulation::~Simulation() = default;

std::string Simulation::physics_name() const { return engine_->physics_name(); }
long Simulation::pair_list_rebuilds() const { return engine_->rebuild_count(); }
int Simulation::candidate_pairs() const { return engine_->pair_count(); }

void Simulation::run_steps(long steps, const std::vector<AnalysisHook>& hooks) {
  if (steps < 0) throw std::invalid_argument("run_steps: step count must be >= 0");
  for (const auto& h : hooks)
    if (h.every_steps <= 0 || !h.call) throw std::invalid_argument("analysis hook needs every_steps > 0 and a callback");
  long left = steps;
  while (left > 0) {
    long chunk = left;
    for (const auto& h : hooks) chunk = std::min(chunk, h.every_steps - steps_ % h.every_steps);
    engine_->advance(chunk);
    steps_ += chunk;
    left -= chunk;
    for (const auto& h : hooks)
      if (steps_ % h.every_steps == 0) h.call(*this);
  }
}

void Simulation::run_for(double duration, const std::vector<AnalysisHook>& hooks) {
  if (!(duration >= 0)) throw std::invalid_argument("run_for: duration must be >= 0");
  run_steps(std::llround(duration / dt_), hooks);
}

bool Simulation::run_until_rest(double kinetic_threshold, double max_duration, const std::vector<AnalysisHook>& hooks) {
  if (!(kinetic_threshold > 0)) throw std::invalid_argument("run_until_rest: kinetic energy threshold must be > 0");
  if (!(max_duration >= 0)) throw std::invalid_argument("run_until_rest: max_duration must be >= 0");
  const long end = steps_ + std::llround(max_duration / dt_);
  while (steps_ < end) {
    run_steps(std::min(settings_.rest_check_interval, end - steps_), hooks);
    EnergyReport r;
    measure_grain_energy(engine_->state(), {0, 0, 0}, r);
    if (r.kinetic() < kinetic_threshold) return true;
  }
  return false;
}

EnergyReport Simulation::energy() const { return engine_->energy(); }

std::vector<GrainDescription> Simulation::grains() const {
  const GrainState& s = engine_->state();
  auto position = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.position);
  auto orientation = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.orientation);
  auto velocity = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.velocity);
  auto angular_velocity = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.angular_velocity);
  auto mass = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.mass);
  auto inertia = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.principal_inertia);
  auto radius = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.bounding_radius);
  auto shape = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.shape_id);
  auto material = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.material_id);
  std::vector<GrainDescription> out(s.count);
  for (int i = 0; i < s.count; ++i) {
    auto& g = out[i];
    const Quat q = orientation(i);
    g.position = to_array(position(i));
    g.velocity = to_array(velocity(i));
    g.angular_velocity = to_array(rotate(q, angular_velocity(i)));
    g.orientation = {q.w, q.x, q.y, q.z};
    g.mass = mass(i);
    g.principal_inertia = to_array(inertia(i));
    g.bounding_radius = radius(i);
    g.shape_id = shape(i);
    g.material_id = material(i);
  }
  return out;
}

}  // namespace talus
