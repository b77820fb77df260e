// The run's watchdog (io/watchdog.hpp) on energy samples whose verdict is
// known: a healthy run passes (a falling grain's kinetic energy is the work
// of gravity), and each finding names its grains: non-finite state, cores
// overlapping, energy from nowhere. The run driver calls this check at every
// energy sample and before every checkpoint (tests/app/cli_test.cpp provokes
// it through talus run).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "io/watchdog.hpp"

namespace {

using talus::EnergyReport;
using talus::io::GrainFrame;
using talus::io::Watchdog;

GrainFrame frame_of(int grains) {
  GrainFrame f;
  f.position.assign(grains, {0, 0, 0});
  f.velocity.assign(grains, {0, 0, 0});
  f.angular_velocity.assign(grains, {0, 0, 0});
  f.orientation.assign(grains, {1, 0, 0, 0});
  return f;
}

EnergyReport at_rest(double potential) {
  EnergyReport e;
  e.gravitational_potential = potential;
  return e;
}

TEST(Watchdog, AHealthyRunPasses) {
  const Watchdog dog(at_rest(1.0), 1e-4);
  int asked = 0;
  auto frame = [&] { ++asked; return frame_of(3); };
  // Falling: the kinetic energy is the potential energy given up; contacts overlap less than the rounding.
  EnergyReport falling = at_rest(0.4);
  falling.translational_kinetic = 0.55;
  falling.elastic = 0.05;
  falling.max_overlap = 1.9e-4;
  falling.max_speed = 3;
  EXPECT_FALSE(dog.check(falling, frame));
  EXPECT_FALSE(dog.check(at_rest(1.0), frame));
  EXPECT_EQ(asked, 0) << "the state is copied only when something is wrong";
}

TEST(Watchdog, NonFiniteStateNamesTheGrains) {
  const Watchdog dog(at_rest(1.0), 1e-4);
  GrainFrame f = frame_of(5);
  f.velocity[3][1] = std::numeric_limits<double>::quiet_NaN();
  f.position[4][2] = std::numeric_limits<double>::infinity();
  EnergyReport e = at_rest(1.0);
  e.translational_kinetic = std::numeric_limits<double>::quiet_NaN();
  const auto found = dog.check(e, [&] { return f; });
  ASSERT_TRUE(found);
  EXPECT_EQ(found->grains, (std::vector<long>{3, 4}));
  EXPECT_NE(found->what.find("not finite"), std::string::npos) << found->what;
  EXPECT_NE(found->hint.find("simulation.safety_factor"), std::string::npos) << found->hint;
  const talus::io::RunUnstable error(*found, 1200, 0.25);
  EXPECT_NE(std::string(error.what()).find("at step 1200 (t = 0.25 s)"), std::string::npos) << error.what();
  EXPECT_NE(std::string(error.what()).find("grains 3, 4"), std::string::npos) << error.what();
}

TEST(Watchdog, CoresMeetingNamesThePairPressedHardest) {
  const Watchdog dog(at_rest(1.0), 1e-4);
  GrainFrame f = frame_of(6);
  f.contact_pairs = {{0, 1}, {2, 5}, {3, 4}};
  f.contact_forces = {{0, 0, 1}, {0, 3, 0}, {2, 0, 0}};
  EnergyReport e = at_rest(1.0);
  e.max_overlap = 2.01e-4;  // beyond 2 r: the cores meet
  const auto found = dog.check(e, [&] { return f; });
  ASSERT_TRUE(found);
  EXPECT_EQ(found->grains, (std::vector<long>{2, 5}));
  EXPECT_NE(found->what.find("cores meet"), std::string::npos) << found->what;
  e.max_overlap = 1.99e-4;
  EXPECT_FALSE(dog.check(e, [&] { return f; }));
}

TEST(Watchdog, EnergyFromNowhereNamesTheFastestGrains) {
  // Start: 0.1 J kinetic, 0.1 J elastic; gravity has given 0.3 J since: 0.5 J to give.
  EnergyReport start = at_rest(1.0);
  start.translational_kinetic = 0.1;
  start.elastic = 0.1;
  const Watchdog dog(start, 1e-4);
  GrainFrame f = frame_of(4);
  f.velocity[1] = {0, 0, 9};
  f.velocity[2] = {5, 0, 0};
  f.velocity[3] = {0, -1, 0};
  EnergyReport now = at_rest(0.7);
  now.translational_kinetic = 0.6;
  now.rotational_kinetic = 0.3;
  now.elastic = 0.09;  // 0.99 J: below 2 x 0.5 J
  EXPECT_FALSE(dog.check(now, [&] { return f; }));
  now.elastic = 0.11;  // 1.01 J
  const auto found = dog.check(now, [&] { return f; });
  ASSERT_TRUE(found);
  EXPECT_EQ(found->grains, (std::vector<long>{1, 2, 3}));
  EXPECT_NE(found->what.find("more than 2 times"), std::string::npos) << found->what;
  // What damping and friction are counted to have dissipated since the start is energy the run had to give too.
  EnergyReport damped = at_rest(0.7);
  damped.translational_kinetic = 0.2;
  damped.dissipated_damping = 0.4;
  damped.dissipated_friction = 0.35;  // 0.95 J with the kinetic energy: below 2 x 0.5 J
  EXPECT_FALSE(dog.check(damped, [&] { return f; }));
  damped.dissipated_damping = 0.5;  // 1.05 J
  const auto overdamped = dog.check(damped, [&] { return f; });
  ASSERT_TRUE(overdamped);
  EXPECT_NE(overdamped->what.find("counted to have dissipated"), std::string::npos) << overdamped->what;
  // Rising again (potential energy above the start's) gives nothing: the bound is the start's own.
  EnergyReport risen = at_rest(1.5);
  risen.translational_kinetic = 0.41;
  EXPECT_TRUE(dog.check(risen, [&] { return f; }));
}

}  // namespace
