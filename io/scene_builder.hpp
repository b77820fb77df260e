#pragma once
// From a parsed Scene to grains: generators run (Voronoi columns, sphere
// beds), explicit grains take their shapes, every shape goes to its body
// frame, masses and inertias follow from the materials' densities; skin,
// domain and capacities are resolved and written back into the Scene so that
// the resolved scene states them. Host code only (no Kokkos): the time step,
// which needs the engine's contact laws, is chosen by io/engine_setup.hpp.
#include <cstdint>
#include <string>
#include <vector>

#include "core/impact_bound.hpp"
#include "core/packing_report.hpp"
#include "core/shape.hpp"
#include "io/scene.hpp"

namespace talus::io {

struct BuiltGrain {
  int shape = 0;  // index into BuiltScene::shapes
  Vector3 position{0, 0, 0};  // centre of mass, world
  Quaternion orientation{1, 0, 0, 0};  // body -> world
  Vector3 velocity{0, 0, 0};
  Vector3 angular_velocity{0, 0, 0};  // world frame
  double volume = 0.0;
  double mass = 0.0;
  Vector3 principal_inertia{0, 0, 0};
  double bounding_radius = 0.0;  // about the centre of mass, rounding included
  int material = 0;              // index into Scene::materials
  int generator = -1;            // index of the generator that made it, -1 for an explicit grain
};

struct GeneratorReport {
  std::string name;
  core::PackingReport packing;
};

// What a fill generator placed.
struct FillReport {
  std::string name;
  std::int64_t grains = 0;
  double region_volume = 0.0;  // m^3
  double solid_volume = 0.0;   // m^3, of the rounded grains
};

struct TimeStepChoice {
  double dt = 0.0;
  double lightest_mass = 0.0;       // kg
  double stiffest = 0.0;            // largest normal stiffness of a material in use, N/m
  double time_scale = 0.0;          // sqrt(m_min / Kn_max), s
  double stability_limit = 0.0;     // one-contact limit of the explicit scheme, s
  ImpactBound impact;               // the fastest impact and the dt that keeps it held
  std::string reason;               // one line: how dt was chosen
};

struct BuiltScene {
  std::vector<core::Shape> shapes;  // body frame
  std::vector<BuiltGrain> grains;
  std::vector<GeneratorReport> generators;  // the columns' packings
  std::vector<FillReport> fills;
  // Walls the generators add (a sphere bed's side walls), which the engine
  // takes after the scene's own; not in the Scene, so the resolved scene
  // states them once, as the generator's keys.
  std::vector<Wall> walls;
  TimeStepChoice time_step;
  Vector3 lo{0, 0, 0}, hi{0, 0, 0};  // bounding box of the grains, rounding included
  double solid_volume = 0.0;
  double total_mass = 0.0;
};

// Builds the grains and resolves skin, domain and capacities into `scene`
// (not the time step: see prepare_scene in io/engine_setup.hpp). Throws
// SceneError (naming the key) for a scene that gives no grain or a shape
// that cannot be made.
BuiltScene build_scene(Scene& scene);

// Bytes of device memory the run needs (state, shapes, pair buffers),
// estimated from the scene; the same on every backend up to alignment.
double estimated_device_bytes(const Scene& scene, const BuiltScene& built);
// The same for one grain (state, pair and feature pair buffers; no shape).
double estimated_bytes_per_grain(const Scene& scene, bool polyhedra);
// Bytes of one feature pair slot in that estimate (the two lists, their
// touching flags and the step's per-entry scratch; the springs are per
// candidate pair: kSpringRecordBytes).
constexpr double kFeaturePairSlotBytes = 110.0;
// Bytes of one spring record (id, xi, last point) in each of the two lists.
constexpr double kSpringRecordBytes = 2.0 * 56.0;

// Memory this machine can give a run now: MemAvailable (Linux), else its
// physical memory; 0 where neither is known.
double available_host_bytes();

}  // namespace talus::io
