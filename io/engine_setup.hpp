#pragma once
// What the engine takes from a built scene (core/scene_description.hpp), and
// the time step: chosen from the lightest grain and the
// stiffest material, or checked when the scene gives one. Kokkos side of
// talus_io (the scene itself is host code in talus_scene).
#include "core/simulation.hpp"
#include "io/scene.hpp"
#include "io/scene_builder.hpp"

namespace talus::io {

// Largest explicit dt accepted, as a fraction of sqrt(m_min / Kn_max); above
// it a scene is refused as unsafe (the one-contact limit is 2, and a grain
// in a packing carries several stiff contacts at once).
constexpr double kMaxSafetyFactor = 0.3;

// Fills built.time_step. Throws SceneError for an unsafe explicit dt.
void choose_time_step(const Scene& scene, BuiltScene& built);

// build_scene, then choose_time_step: a scene ready to run or inspect.
BuiltScene prepare_scene(Scene& scene);

// The engine's input for every shape family (talus:: names: the engine's
// types, not the scene file's of the same name). Materials given by a
// restitution coefficient take the equivalent damping ratio.
::talus::SceneDescription engine_scene(const Scene& scene, const BuiltScene& built);
// Every wall of the run in the engine's order: the scene's [[walls]], then
// its generators' side walls.
std::vector<Wall> all_walls(const Scene& scene, const BuiltScene& built);

::talus::SimulationSettings engine_settings(const Scene& scene, const BuiltScene& built);
::talus::Material engine_material(const Material& material);

}  // namespace talus::io
