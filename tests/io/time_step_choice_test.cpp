// The automatic time step's mass rule (simulation.dt_mass): dt =
// safety_factor * sqrt(m / Kn_max) with m the lightest grain, the mean or a
// percentile (nearest rank) of the masses, computed here from the spheres'
// radii; a rule whose dt would pass the lightest grain's one-contact limit
// is refused, naming the key.
#include "test_paths.hpp"
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "io/engine_setup.hpp"
#include "io/scene_parser.hpp"
#include <kernels/constants.hpp>

namespace {

// Four spheres of radii 1, 2, 3 and 4 mm, apart, above a base.
std::string spheres(const std::vector<double>& radii) {
  std::string text = R"(
[simulation]
end = "duration"
duration = 0.01
safety_factor = 0.05
[[materials]]
name = "glass"
density = 2500
normal_stiffness = 1e5
restitution = 0.5
friction = 0.3
[[walls]]
name = "base"
material = "glass"
)";
  double x = 0;
  for (const double r : radii) {
    text += "[[grains]]\nshape = \"sphere\"\nradius = " + std::to_string(r) + "\nposition = [" + std::to_string(x) +
            ", 0, 0.02]\nmaterial = \"glass\"\n";
    x += 0.01;
  }
  return text;
}

double chosen_dt(const std::string& text, const std::vector<std::string>& overrides) {
  talus::io::Scene scene = talus::io::parse_scene_text(text, "scene.toml", overrides);
  return talus::io::prepare_scene(scene).time_step.dt;
}

double mass(double r) { return 2500.0 * 4.0 / 3.0 * talus::kPi * r * r * r; }

TEST(TimeStepChoice, TheMassRuleScalesTheAutomaticStep) {
  const std::vector<double> radii{0.001, 0.002, 0.003, 0.004};
  const std::string text = spheres(radii);
  const double k = 1e5;
  EXPECT_NEAR(chosen_dt(text, {}), 0.05 * std::sqrt(mass(0.001) / k), 1e-12 * std::sqrt(mass(0.001) / k));
  double mean = 0;
  for (const double r : radii) mean += mass(r) / 4.0;
  EXPECT_NEAR(chosen_dt(text, {"simulation.dt_mass=mean"}), 0.05 * std::sqrt(mean / k), 1e-12 * std::sqrt(mean / k));
  // Nearest rank of 4: percentiles up to 25 take the first mass, up to 50 the second, 60 the third.
  const auto at = [&](const std::string& p) {
    return chosen_dt(text, {"simulation.dt_mass=percentile", "simulation.dt_mass_percentile=" + p});
  };
  EXPECT_NEAR(at("25"), 0.05 * std::sqrt(mass(0.001) / k), 1e-12);
  EXPECT_NEAR(at("26"), 0.05 * std::sqrt(mass(0.002) / k), 1e-12);
  EXPECT_NEAR(at("60"), 0.05 * std::sqrt(mass(0.003) / k), 1e-12);
  EXPECT_NEAR(at("100"), 0.05 * std::sqrt(mass(0.004) / k), 1e-12);
  // The default percentile is 5: the lightest of four.
  EXPECT_EQ(chosen_dt(text, {"simulation.dt_mass=percentile"}), chosen_dt(text, {}));
}

TEST(TimeStepChoice, ARuleThatPassesTheLightestGrainsLimitIsRefused) {
  // One light grain among heavy ones: the mean is 48 times the lightest, and
  // 0.3 sqrt(m_mean / k) is above the lightest pair's limit 2 (sqrt(1 +
  // zeta^2) - zeta) sqrt(m_min / 2k) (about 1.2 sqrt(m_min / k) at e = 0.5).
  const std::string text = spheres({0.001, 0.004, 0.004, 0.004});
  talus::io::Scene scene =
      talus::io::parse_scene_text(text, "scene.toml", {"simulation.dt_mass=mean", "simulation.safety_factor=0.3"});
  try {
    talus::io::prepare_scene(scene);
    FAIL() << "accepted";
  } catch (const talus::io::SceneError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("simulation.dt_mass: unsafe time step"), std::string::npos) << message;
    EXPECT_NE(message.find("dt_mass = \"lightest\""), std::string::npos) << message;
  }
  // The lightest rule at the same safety factor is within the limit.
  EXPECT_GT(chosen_dt(text, {"simulation.safety_factor=0.3"}), 0);
}

}  // namespace
