#include "io/run_engine.hpp"

#include "io/engine_setup.hpp"

namespace talus::io {

RunEngine::RunEngine(const Scene& scene, const BuiltScene& built)
    : sim_(engine_scene(scene, built), engine_settings(scene, built)), walls_move_(any_wall_moves(scene.walls)) {}

void RunEngine::import_state(const EngineState& state, std::int64_t step) {
  sim_.step_engine().import_state(state);
  sim_.set_step_count(static_cast<long>(step));
}

GrainFrame RunEngine::frame() const {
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

EngineState engine_state_of(const Checkpoint& c) {
  EngineState state;
  for (const std::string& name : c.names()) {
    if (name.rfind("engine.", 0) != 0) continue;
    if (c.is_doubles(name))
      state.reals[name.substr(7)] = c.doubles(name);
    else
      state.integers[name.substr(7)] = c.integers(name);
  }
  return state;
}

std::unique_ptr<RunEngine> make_run_engine(const Scene& scene, const BuiltScene& built) {
  return std::make_unique<RunEngine>(scene, built);
}

}  // namespace talus::io
