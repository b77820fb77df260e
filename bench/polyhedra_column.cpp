// Speed of the polyhedral step on a Voronoi column released on the base, and
// the size of its feature pair lists. Prints one line per measurement window.
//
//   talus_polyhedra_column [side=0.05] [height=0.1] [d=0.002] [seed=1]
//                          [settle=200] [steps=1000] [stiffness_ratio=1e6] [skin=0.1]
//                          [team_per_pair=-1]
//
// The column: square cross-section `side`, height `height`, cells of size d
// (r = 0.1 d, 20 % removed), rho = 2650 kg/m^3, on a base with mu_w = 0.4;
// grains mu_p = 0.4, e = 0.2, Kt = Kn / 2 and Kn = stiffness_ratio rho g d^2
// (1e6 is the paper-equivalent value, docs/contact_model.md), dt = 0.035
// sqrt(m_mean / Kn); the pair list skin and feature listing margin is `skin` x d
// (0.1: the reference model's 2 alpha).
// team_per_pair: 0 a thread per grain pair, 1 a team per grain pair
// (GrainPairParallelism, docs/polyhedral_step.md), -1 the backend's choice.
// `settle` steps run untimed first (the first list build and the start of the
// collapse), then `steps` steps are timed.
#include "core/polyhedral_grains.hpp"
#include "core/simulation.hpp"
#include "core/voronoi_packing.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <stdexcept>
#include <string>

namespace {

std::map<std::string, double> parse(int argc, char** argv) {
  std::map<std::string, double> o = {{"side", 0.05},  {"height", 0.1}, {"d", 0.002},           {"seed", 1},
                                     {"settle", 200}, {"steps", 1000}, {"stiffness_ratio", 1e6},
                                     {"skin", 0.1},   {"team_per_pair", -1}};
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    const auto eq = arg.find('=');
    if (eq == std::string::npos || !o.count(arg.substr(0, eq)))
      throw std::invalid_argument("unknown argument '" + arg + "'; use key=value with a key of the header comment");
    o[arg.substr(0, eq)] = std::stod(arg.substr(eq + 1));
  }
  return o;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

int main(int argc, char** argv) {
  Kokkos::ScopeGuard kokkos(argc, argv);
  try {
    const auto o = parse(argc, argv);
    const double rho = 2650, g = 9.81, d = o.at("d");
    talus::core::PackingParams params;
    params.section = talus::core::CrossSection::square(o.at("side"));
    params.height = o.at("height");
    params.cell_size = d;
    params.seed = static_cast<std::uint64_t>(o.at("seed"));
    auto t0 = std::chrono::steady_clock::now();
    const talus::core::Packing packing = talus::core::generate_voronoi_packing(params);
    const double t_pack = seconds_since(t0);

    const double kn = o.at("stiffness_ratio") * rho * g * d * d;
    const talus::Material grain{kn, 0.5 * kn, talus::damping_ratio_from_restitution(0.2), 0.4};
    talus::SceneDescription scene;
    scene.materials = {grain};
    talus::WallDescription base;
    base.material = grain;
    scene.walls = {base};
    talus::add_voronoi_packing(scene, packing, rho);
    const double reach = o.at("side") * 3 + o.at("height") * 2;
    scene.domain_lo = {-reach, -reach, -0.01};
    scene.domain_hi = {reach, reach, o.at("height") * 1.5};
    scene.skin = o.at("skin") * d;  // 0.1 d = 2 alpha, alpha = 0.05 d (docs/contact_model.md)
    double m_mean = 0;
    for (const auto& gr : scene.grains) m_mean += gr.mass;
    m_mean /= scene.grains.size();
    talus::SimulationSettings settings;
    settings.time_step = 0.035 * std::sqrt(m_mean / kn);
    settings.track_energy = false;
    if (o.at("team_per_pair") >= 0)
      settings.parallelism = o.at("team_per_pair") > 0 ? talus::GrainPairParallelism::TeamPerPair
                                                       : talus::GrainPairParallelism::ThreadPerPair;
    t0 = std::chrono::steady_clock::now();
    auto engine = talus::make_step_engine(scene, settings).engine;
    const double t_build = seconds_since(t0);
    const long n = static_cast<long>(scene.grains.size());
    std::printf("grains %ld  packing %.2f s  step build %.2f s  dt %.3e s  Kn %.4g N/m  threads %d  %s per grain pair\n",
                n, t_pack, t_build, settings.time_step, kn, Kokkos::DefaultExecutionSpace().concurrency(),
                settings.parallelism == talus::GrainPairParallelism::TeamPerPair ? "team" : "thread");

    engine->advance(static_cast<long>(o.at("settle")));
    const long rebuilds0 = engine->rebuild_count();
    const talus::ContactWork work0 = engine->contact_work();
    const long steps = static_cast<long>(o.at("steps"));
    Kokkos::fence();
    t0 = std::chrono::steady_clock::now();
    engine->advance(steps);
    Kokkos::fence();
    const double t_run = seconds_since(t0);
    const talus::ContactWork work = engine->contact_work();
    const talus::FeaturePairCensus c = talus::census_feature_pairs(scene, engine->state());
    const talus::EnergyReport r = engine->energy();
    std::printf("timed %ld steps in %.2f s: %.4g particle-steps/s, %ld pair list rebuilds, skin %.3g d\n", steps,
                t_run, n * steps / t_run, engine->rebuild_count() - rebuilds0, o.at("skin"));
    std::printf("candidate pairs %d (%.2f per grain), touching pairs %d (%.2f per grain), wall contacts %d\n",
                c.candidate_pairs, 2.0 * c.candidate_pairs / n, c.touching_pairs, 2.0 * c.touching_pairs / n,
                r.wall_contacts);
    std::printf("feature pairs listed %ld: %.1f per touching grain pair (all candidates: %.1f per pair), "
                "contacts %.2f per touching pair, exact tests %.1f per candidate pair\n",
                c.listed, c.listed_per_touching_pair(), c.candidate_pairs ? double(c.listed) / c.candidate_pairs : 0,
                c.touching_pairs ? double(c.contacts) / c.touching_pairs : 0,
                c.candidate_pairs ? double(c.exact_tests) / c.candidate_pairs : 0);
    std::printf("listed feature pairs within r_i + r_j (evaluated exactly right after a listing): %ld (%.1f %%)\n",
                c.within_reach, c.listed ? 100.0 * c.within_reach / c.listed : 0);
    const double exact_per_step = double(work.exact_evaluations - work0.exact_evaluations) / steps;
    std::printf("in the timed steps: %ld feature pair listings, %.4g exact evaluations per step (%.2f %% of the "
                "listed feature pairs)\n",
                work.feature_listings - work0.feature_listings, exact_per_step,
                c.listed ? 100.0 * exact_per_step / c.listed : 0);
    std::printf("kinetic energy %.4g J, max overlap %.3g d\n", r.kinetic(), r.max_overlap / d);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "talus_polyhedra_column: %s\n", e.what());
    return 1;
  }
  return 0;
}
