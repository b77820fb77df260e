// A sphere on an incline (tilted gravity, plane base): rolls without slip with
// a = 5/7 g sin(theta) when tan(theta) < 7/2 mu, slides with
// a = g (sin(theta) - mu cos(theta)) above.
#include <gtest/gtest.h>

#include <cstdio>

#include "tests/physics/impact_helpers.hpp"

namespace talus::test {
namespace {

constexpr double kG = 9.81;

struct Motion {
  double acceleration;  // fitted along the slope
  double slip_ratio;    // omega R / v at the end (1: rolling)
};

// Least-squares fit of x(t) = x0 + v0 t + a t^2 / 2.
double fit_acceleration(const std::vector<double>& t, const std::vector<double>& x) {
  double S[5] = {0, 0, 0, 0, 0}, B[3] = {0, 0, 0};
  for (std::size_t k = 0; k < t.size(); ++k) {
    double p = 1;
    for (int e = 0; e < 5; ++e, p *= t[k]) S[e] += p;
    B[0] += x[k];
    B[1] += x[k] * t[k];
    B[2] += x[k] * t[k] * t[k];
  }
  // Normal equations for (c0, c1, c2), solved by Cramer's rule.
  const double M[3][3] = {{S[0], S[1], S[2]}, {S[1], S[2], S[3]}, {S[2], S[3], S[4]}};
  auto det = [](const double A[3][3]) {
    return A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
           A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  };
  double M2[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) M2[r][c] = c == 2 ? B[r] : M[r][c];
  return 2 * det(M2) / det(M);
}

Motion roll_down(double theta, double mu) {
  const double kn = 1e3;  // soft: a long roll in few steps (overlap 1e-4 R)
  SceneDescription scene = open_scene({kG * std::sin(theta), 0, -kG * std::cos(theta)});
  scene.domain_lo = {-0.05, -0.01, -0.01};
  scene.domain_hi = {0.3, 0.01, 0.01};
  const Material m = make_material(kn, 2.0 / 7.0 * kn, 0.3, mu);
  scene.materials = {m};
  WallDescription base;
  base.material = m;
  scene.walls = {base};
  GrainDescription& g = scene.grains[add_sphere(scene, {0, 0, kRadius}, kRadius, kDensity, 0)];
  g.position[2] = kRadius - g.mass * kG * std::cos(theta) / (0.5 * kn);  // static overlap of the series stiffness
  Simulation sim(scene);
  std::vector<double> t, x;
  const AnalysisHook sample{20, [&](const Simulation& s) {
                              t.push_back(s.time());
                              x.push_back(s.grains()[0].position[0]);
                            }};
  sim.run_for(0.03, {sample});
  const auto end = sim.grains()[0];
  return {fit_acceleration(t, x), end.angular_velocity[1] * kRadius / end.velocity[0]};
}

TEST(Incline, RollsWithoutSlipBelowThreshold) {
  const double mu = 0.5;
  for (double deg : {10.0, 25.0, 45.0}) {
    const double theta = deg * kPi / 180;
    ASSERT_LT(std::tan(theta), 3.5 * mu);
    const Motion m = roll_down(theta, mu);
    const double a = 5.0 / 7.0 * kG * std::sin(theta);
    std::printf("incline %.0f deg mu=%.2f (rolling): a=%.5f m/s^2, theory %.5f, omega R / v = %.5f\n", deg, mu,
                m.acceleration, a, m.slip_ratio);
    EXPECT_NEAR(m.acceleration, a, 0.01 * a);
    EXPECT_NEAR(m.slip_ratio, 1.0, 0.01);
  }
}

TEST(Incline, SlidesAboveThreshold) {
  const double mu = 0.1;
  for (double deg : {25.0, 35.0, 50.0}) {
    const double theta = deg * kPi / 180;
    ASSERT_GT(std::tan(theta), 3.5 * mu);
    const Motion m = roll_down(theta, mu);
    const double a = kG * (std::sin(theta) - mu * std::cos(theta));
    std::printf("incline %.0f deg mu=%.2f (sliding): a=%.5f m/s^2, theory %.5f, omega R / v = %.5f\n", deg, mu,
                m.acceleration, a, m.slip_ratio);
    EXPECT_NEAR(m.acceleration, a, 0.01 * a);
    EXPECT_LT(m.slip_ratio, 0.99);
  }
}

}  // namespace
}  // namespace talus::test
