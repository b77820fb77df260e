// Energy balance on a collapse (tests/stability/README.md): a reduced tall
// column (1 cm x 1 cm x 1.6 cm of d = 2 mm Voronoi grains, aspect 1.6) with
// damping and friction collapses for 0.04 s. The work of gravity (the drop
// of potential energy) must equal kinetic + elastic + dissipated (normal
// damping and tangential slip) within 1 % of that work, at every sample once
// the column has fallen (work above a tenth of its final value).
#include "core/simulation.hpp"

#include "io/engine_setup.hpp"
#include "io/scene_parser.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

namespace talus::test {
namespace {

// The automatic dt by each mass rule (simulation.dt_mass, docs/time_step.md):
// the column built through the scene pipeline at the paper scenes' safety
// factor 0.035, its dt scaled by the lightest grain, the 5th percentile of
// the masses and the mean, each run for the same 0.04 s. In a Voronoi
// packing the lightest grain is a sliver, so the heavier rules step it at a
// larger fraction of its own sqrt(m / Kn) (this column's mean grain is 2.7
// times its lightest; the paper's 25k column's, 6: tests/stability/README.md
// has what that does). Each must balance the work of gravity within 1 %,
// dissipate, and keep every overlap below the sphero-radius.
constexpr const char* kRuleColumn = R"(
[simulation]
dt = "auto"
safety_factor = 0.035
end = "duration"
duration = 0.04
seed = 13
[[materials]]
name = "grain"
density = 2650.0
normal_stiffness = 104.0      # 1e3 rho g d^2, the suite's stiffness
tangential_stiffness = 52.0
restitution = 0.2
friction = 0.4
[[walls]]
name = "base"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
material = "grain"
[[generators]]
type = "column"
name = "column"
cross_section = "square"
side = 0.01
height = 0.016
cell_size = 0.002
sphero_radius = 0.0002
removal_fraction = 0.2
material = "grain"
[output]
frame_interval = 0.04
)";

TEST(CollapseEnergy, BalancesAtTheDtOfEveryMassRule) {
  const std::pair<io::TimeStepMass, const char*> rules[] = {
      {io::TimeStepMass::Lightest, "lightest"}, {io::TimeStepMass::Percentile, "5th percentile"},
      {io::TimeStepMass::Mean, "mean"}};
  double dt_lightest = 0;
  for (const auto& [rule, name] : rules) {
    io::Scene scene = io::parse_scene_text(kRuleColumn, "rule_column.toml");
    scene.simulation.dt_mass = rule;
    const io::BuiltScene built = io::prepare_scene(scene);
    const SceneDescription engine_scene = io::engine_scene(scene, built);
    const SimulationSettings settings = io::engine_settings(scene, built);
    double m_min = engine_scene.grains.front().mass, m_mean = 0;
    for (const auto& g : engine_scene.grains) {
      m_min = std::min(m_min, g.mass);
      m_mean += g.mass;
    }
    m_mean /= static_cast<double>(engine_scene.grains.size());
    const double dt = settings.time_step;
    if (rule == io::TimeStepMass::Lightest) dt_lightest = dt;
    auto engine = make_step_engine(engine_scene, settings).engine;
    const EnergyReport start = engine->energy();
    const long steps = std::lround(0.04 / dt), every = std::max(1L, steps / 25);
    std::vector<std::pair<double, double>> samples;  // (work, imbalance)
    EnergyReport end;
    double max_overlap = 0;
    for (long done = 0; done < steps; done += every) {
      engine->advance(every);
      end = engine->energy();
      max_overlap = std::max(max_overlap, end.max_overlap);
      const double work = start.gravitational_potential - end.gravitational_potential;
      const double stored = (end.kinetic() - start.kinetic()) + (end.elastic - start.elastic) +
                            end.dissipated_damping + end.dissipated_friction - start.dissipated_damping -
                            start.dissipated_friction;
      samples.emplace_back(work, stored - work);
    }
    const double final_work = samples.back().first;
    double worst = 0;
    for (const auto& [work, imbalance] : samples)
      if (work > 0.1 * final_work) worst = std::max(worst, std::fabs(imbalance) / work);
    const double kn = scene.materials.front().normal_stiffness;
    std::printf("dt by the %s grain: %.3e s (%.2fx the lightest rule's), %.4f sqrt(m_min / Kn); m_mean / m_min = %.2f; "
                "%ld steps; worst imbalance %.2e of the work; max overlap %.2f r\n",
                name, dt, dt / dt_lightest, dt / std::sqrt(m_min / kn), m_mean / m_min, steps, worst,
                max_overlap / 0.0002);
    EXPECT_GT(end.dissipated_damping, 0.01 * final_work) << name;
    EXPECT_GT(end.dissipated_friction, 0.01 * final_work) << name;
    EXPECT_LT(worst, 0.01) << name;
    EXPECT_LT(max_overlap, 0.0002) << name;
  }
}

}  // namespace
}  // namespace talus::test
