// Energy balance on a collapse (tests/stability/README.md): a reduced tall
// column (1 cm x 1 cm x 1.6 cm of d = 2 mm Voronoi grains, aspect 1.6) with
// damping and friction collapses for 2500 steps. The work of gravity (the
// drop of potential energy) must equal kinetic + elastic + dissipated
// (normal damping and tangential slip) within 1 % of that work, at every
// sample once the column has fallen (work above a tenth of its final value).
#include "tests/polyhedra/voronoi_column.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

namespace talus::test {
namespace {

TEST(CollapseEnergy, GravityWorkEqualsKineticElasticAndDissipated) {
  const Column c = make_column(13, 0.016);
  auto engine = make_step_engine(c.scene, c.settings).engine;
  const EnergyReport start = engine->energy();
  const long steps = 2500, every = 100;
  struct Sample {
    double work, imbalance;
  };
  std::vector<Sample> samples;
  EnergyReport end;
  for (long done = 0; done < steps; done += every) {
    engine->advance(every);
    end = engine->energy();
    const double work = start.gravitational_potential - end.gravitational_potential;
    const double stored = (end.kinetic() - start.kinetic()) + (end.elastic - start.elastic) + end.dissipated_damping +
                          end.dissipated_friction - start.dissipated_damping - start.dissipated_friction;
    samples.push_back({work, stored - work});
  }
  const double final_work = samples.back().work;
  double worst = 0;
  for (const Sample& s : samples)
    if (s.work > 0.1 * final_work) worst = std::max(worst, std::fabs(s.imbalance) / s.work);
  std::printf("%zu grains: gravity's work %.4e J, kinetic %.3e, elastic %.3e, damping %.3e, friction %.3e J; worst "
              "imbalance %.2e of the work\n",
              c.scene.grains.size(), final_work, end.kinetic(), end.elastic, end.dissipated_damping,
              end.dissipated_friction, worst);
  EXPECT_GT(end.dissipated_damping, 0.01 * final_work) << "the collapse must dissipate for the balance to say much";
  EXPECT_GT(end.dissipated_friction, 0.01 * final_work);
  EXPECT_LT(worst, 0.01);
}

}  // namespace
}  // namespace talus::test
