// Particle-steps per second of the sphere step on a settled bed (default 1e5
// spheres of 2 mm on a frictional base inside four walls, skin 0.1 d: the
// set-up of the LAMMPS reference in bench/README.md). The bed is poured from
// a loose lattice and settled first (not timed), then whole steps are timed.
//
//   OMP_NUM_THREADS=2 OMP_PROC_BIND=false build/<dir>/bench/talus_sphere_bed_bench
//   TALUS_BENCH_GRAINS=20000 ... for a smaller bed
#include <benchmark/benchmark.h>

#include <Kokkos_Core.hpp>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "core/sphere_bed.hpp"

namespace {

using namespace talus;

int grain_count_from_environment() {
  const char* v = std::getenv("TALUS_BENCH_GRAINS");
  if (!v) return 100000;
  const int n = std::atoi(v);
  if (n <= 0) {
    std::fprintf(stderr, "TALUS_BENCH_GRAINS must be a positive integer (got '%s')\n", v);
    std::exit(2);
  }
  return n;
}

SceneDescription settled_bed_scene(int n) {
  SphereBedSpec spec;
  spec.grain_count = n;
  spec.grains_across = 60;  // 1e5 grains: 28 layers
  spec.spacing = 1.02;
  spec.jitter = 0.01;
  Material m;
  // Soft (max overlap about 1.5 % d under 28 layers) so the bed settles in
  // few steps; the cost of a step does not depend on Kn.
  m.normal_stiffness = 100;
  m.tangential_stiffness = 2.0 / 7.0 * m.normal_stiffness;
  m.damping_ratio = damping_ratio_from_restitution(0.2);
  m.friction = 0.4;
  spec.grain_material = m;
  spec.wall_material = m;
  return make_poured_sphere_bed(spec);
}

// The settled state, shared by the timed variants.
std::vector<GrainDescription>& settled_grains(SceneDescription& scene) {
  static std::vector<GrainDescription> grains;
  if (grains.empty()) {
    SimulationSettings settings;
    settings.track_energy = false;
    settings.time_step_safety = 0.1;  // settling only; the timed steps use the default
    Simulation sim(scene, settings);
    const double m = scene.grains[0].mass;
    const double threshold = 1e-6 * scene.grains.size() * m * 9.81 * 2e-3;
    Kokkos::Timer timer;
    const bool rested = sim.run_until_rest(threshold, 0.12);
    const EnergyReport r = sim.energy();
    std::fprintf(stderr,
                 "settling: %zu grains, %s after %.3f s simulated (%ld steps, %.1f s wall); %d pair + %d wall "
                 "contacts (%.2f per grain), max speed %.2e m/s\n",
                 scene.grains.size(), rested ? "at rest" : "NOT at rest (time cap)", sim.time(), sim.step_count(),
                 timer.seconds(), r.pair_contacts, r.wall_contacts,
                 double(r.pair_contacts + r.wall_contacts) / scene.grains.size(), r.max_speed);
    grains = sim.grains();
  }
  return grains;
}

void settled_bed_step(benchmark::State& state, bool track_energy) {
  static SceneDescription scene = settled_bed_scene(grain_count_from_environment());
  SceneDescription settled = scene;
  settled.grains = settled_grains(scene);
  SimulationSettings settings;
  settings.track_energy = track_energy;
  Simulation sim(settled, settings);
  const long steps_per_iteration = 100;
  for (auto _ : state) {
    sim.run_steps(steps_per_iteration);
    Kokkos::fence();
  }
  const double grains = static_cast<double>(settled.grains.size());
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(grains * steps_per_iteration * state.iterations(), benchmark::Counter::kIsRate);
  state.counters["grains"] = grains;
  state.counters["candidate_pairs_per_grain"] = sim.candidate_pairs() / grains;
  const EnergyReport r = sim.energy();
  state.counters["contacts_per_grain"] = (r.pair_contacts + r.wall_contacts) / grains;
  state.counters["rebuilds"] = static_cast<double>(sim.pair_list_rebuilds());
  state.SetLabel(sim.physics_name());
}

}  // namespace

int main(int argc, char** argv) {
  Kokkos::ScopeGuard kokkos(argc, argv);
  benchmark::RegisterBenchmark("SettledBed/step", settled_bed_step, false)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->MinTime(3.0);
  benchmark::RegisterBenchmark("SettledBed/step_with_energy_tracking", settled_bed_step, true)
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->MinTime(3.0);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
