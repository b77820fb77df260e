#include "io/run_engine.hpp"

#include "core/polyhedral_grains.hpp"
#include "core/simulation.hpp"
#include "io/engine_setup.hpp"

namespace talus::io {

namespace {

class SphereEngine final : public RunEngine {
 public:
  SphereEngine(const Scene& scene, const BuiltScene& built)
      : sim_(engine_scene(scene, built), engine_settings(scene, built)) {}
  double time_step() const override { return sim_.time_step(); }
  std::int64_t step_count() const override { return sim_.step_count(); }
  void run_steps(std::int64_t steps) override { sim_.run_steps(steps); }
  EnergyReport energy() const override { return sim_.energy(); }
  std::string physics_name() const override { return sim_.physics_name(); }
  void rebuild_now() override { sim_.step_engine().rebuild_now(); }
  EngineState export_state() const override { return sim_.step_engine().export_state(); }
  void import_state(const EngineState& state, std::int64_t step) override {
    sim_.step_engine().import_state(state);
    sim_.set_step_count(static_cast<long>(step));
  }
  std::vector<PairForceRecord> touching_pair_forces() const override {
    return sim_.step_engine().touching_pair_forces();
  }
  GrainFrame frame() const override {
    GrainFrame f;
    f.time = sim_.time();
    f.step = sim_.step_count();
    for (const GrainDescription& g : sim_.grains()) {
      f.position.push_back(g.position);
      f.orientation.push_back(g.orientation);
      f.velocity.push_back(g.velocity);
      f.angular_velocity.push_back(g.angular_velocity);
    }
    return f;
  }

 private:
  ::talus::Simulation sim_;
};

class PolyhedralEngine final : public RunEngine {
 public:
  PolyhedralEngine(const Scene& scene, const BuiltScene& built) : dt_(built.time_step.dt) {
    const ::talus::SceneDescription description = engine_scene(scene, built);
    PolyhedralScene p;
    p.shapes = built.shapes;
    for (std::size_t i = 0; i < built.grains.size(); ++i) {
      const BuiltGrain& g = built.grains[i];
      PolyhedralGrainDescription d;
      d.shape_id = g.shape;
      d.position = g.position;
      d.orientation = g.orientation;
      d.velocity = g.velocity;
      d.angular_velocity = g.angular_velocity;
      d.mass = g.mass;
      d.principal_inertia = g.principal_inertia;
      d.material_id = g.material;
      p.grains.push_back(d);
    }
    p.materials = description.materials;
    p.walls = description.walls;
    p.gravity = description.gravity;
    p.domain_lo = description.domain_lo;
    p.domain_hi = description.domain_hi;
    p.skin = description.skin;
    PolyhedralStepSettings settings;
    settings.time_step = dt_;
    settings.pairs_per_grain = static_cast<int>(scene.simulation.pairs_per_grain.value_or(16));
    settings.feature_pairs_per_grain = static_cast<int>(scene.simulation.feature_pairs_per_grain);
    settings.track_energy = true;
    engine_ = make_polyhedral_step(p, settings);
  }
  double time_step() const override { return dt_; }
  std::int64_t step_count() const override { return steps_; }
  void run_steps(std::int64_t steps) override {
    engine_->advance(static_cast<long>(steps));
    steps_ += steps;
  }
  EnergyReport energy() const override { return engine_->energy(); }
  std::string physics_name() const override { return engine_->physics_name(); }
  void rebuild_now() override { engine_->rebuild_now(); }
  EngineState export_state() const override { return engine_->export_state(); }
  void import_state(const EngineState& state, std::int64_t step) override {
    engine_->import_state(state);
    steps_ = step;
  }
  std::vector<PairForceRecord> touching_pair_forces() const override { return engine_->touching_pair_forces(); }
  GrainFrame frame() const override {
    const GrainState& s = engine_->state();
    auto position = Kokkos::create_mirror_view(s.position);
    auto orientation = Kokkos::create_mirror_view(s.orientation);
    auto velocity = Kokkos::create_mirror_view(s.velocity);
    auto omega = Kokkos::create_mirror_view(s.angular_velocity);
    Kokkos::deep_copy(position, s.position);
    Kokkos::deep_copy(orientation, s.orientation);
    Kokkos::deep_copy(velocity, s.velocity);
    Kokkos::deep_copy(omega, s.angular_velocity);
    GrainFrame f;
    f.time = time();
    f.step = steps_;
    for (int i = 0; i < s.count; ++i) {
      const Vec3 x = position(i), v = velocity(i);
      const Quat q = orientation(i);
      const Vec3 w = rotate(q, omega(i));  // the device keeps it in the body frame
      f.position.push_back({x.x, x.y, x.z});
      f.orientation.push_back({q.w, q.x, q.y, q.z});
      f.velocity.push_back({v.x, v.y, v.z});
      f.angular_velocity.push_back({w.x, w.y, w.z});
    }
    return f;
  }

 private:
  double dt_;
  std::int64_t steps_ = 0;
  std::unique_ptr<StepEngine> engine_;
};

}  // namespace

bool needs_polyhedral_step(const BuiltScene& built) {
  for (const core::Shape& shape : built.shapes)
    if (!shape.is_sphere()) return true;
  return false;
}

std::unique_ptr<RunEngine> make_run_engine(const Scene& scene, const BuiltScene& built) {
  if (needs_polyhedral_step(built)) return std::make_unique<PolyhedralEngine>(scene, built);
  return std::make_unique<SphereEngine>(scene, built);
}

}  // namespace talus::io
