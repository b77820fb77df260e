// Cylinder walls and prescribed wall motion against theory: a sphere dragged
// by a moving plane (a belt), a flat box carried up a rotating drum to its
// friction angle, spheres resting in and on cylinders, the schedule's pose
// (one segment and several), a sphere lifted segment by segment, and a
// resumed run with a moving wall bitwise the uninterrupted one.
#include "tests/polyhedra/polyhedra_helpers.hpp"

#include <kernels/wall_motion.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace talus::test {
namespace {

constexpr double kG = 9.81;

WallDescription cylinder_wall(const Material& m, const Array3& point, const Array3& axis, double radius,
                              bool inside) {
  WallDescription w;
  w.kind = WallKind::Cylinder;
  w.point = point;
  w.normal = axis;
  w.radius = radius;
  w.inside = inside;
  w.material = m;
  return w;
}

Eigen::Vector3d velocity_of(const StepEngine& engine, int i) { return host_state(engine).velocity[i]; }

// Height of the centre of a rounded box (outer half sizes half_x along the
// drum's circumference, half_z up, sphero-radius r) standing level at the
// bottom of a drum of radius R about a horizontal axis at z = 0: its lower
// core corners at R - r from the axis, touching it at zero overlap.
double resting_centre_z(double R, double half_x, double half_z, double r) {
  return -std::sqrt((R - r) * (R - r) - (half_x - r) * (half_x - r)) + (half_z - r);
}

// A sphere at rest on a belt that starts at V: friction accelerates it and
// spins it up until it rolls, which conserves the angular momentum about the
// contact point (friction has no arm about it), so the sphere ends at
// v = 2/7 V, reached after t = 2V / (7 mu g). Criterion: within 1 % of 2/7 V
// after 3 t (the tangential spring's ringing damped by then, averaged over
// the last 200 steps).
TEST(MovingWall, ABeltDragsARestingSphereToTwoSeventhsOfItsSpeed) {
  const double radius = 0.005, mu = 0.3, belt = 0.1;
  SceneDescription scene = open_scene({0, 0, -kG}, 0.2);
  const Material m = make_material(1e4, 5e3, 0.3, mu);
  scene.materials = {m};
  WallDescription base = base_wall(m);
  base.velocity = {belt, 0, 0};
  scene.walls = {base};
  const double mass = 4.0 / 3.0 * M_PI * radius * radius * radius * kDensity;
  add_sphere(scene, {0, 0, radius - mass * kG / 1e4}, radius, kDensity);
  SimulationSettings settings;
  auto built = make_step_engine(scene, settings);
  const double slip_time = 2 * belt / (7 * mu * kG);
  const long steps = static_cast<long>(3 * slip_time / built.time_step);
  built.engine->advance(steps - 200);
  double mean = 0;
  for (int k = 0; k < 200; ++k) {
    built.engine->advance(1);
    mean += velocity_of(*built.engine, 0).x() / 200;
  }
  EXPECT_NEAR(mean, 2.0 / 7.0 * belt, 0.01 * 2.0 / 7.0 * belt);
}

// A flat rounded box (10 x 6 x 1.5 mm, flat enough not to tip: height /
// width < 1 / mu) at the bottom of a drum of radius 0.1 m turning at 0.3 rad/s
// about the horizontal y axis: static friction carries it up until gravity's
// pull along the wall exceeds mu times its push into it, at the angle
// atan(mu) from the bottom (26.57 degrees for mu = 0.5); then it slips (and,
// friction still pulling it up, overshoots before it slides back). The box's
// base spans 3.4 degrees of the drum, so its corners' normals tilt by 1.7
// degrees either way; the centrifugal push adds omega^2 R / g = 0.1 % to the
// normal force. The slip is seen once the box's speed falls 1 % below omega
// times its distance from the axis, about 0.0135 s (0.23 degrees of turn)
// after it starts (gravity's excess over friction grows from zero).
// Criterion: carried at the drum's speed, and the slip seen within 1 degree
// of atan(mu).
TEST(MovingWall, ARotatingDrumCarriesAFlatBoxUpToItsFrictionAngle) {
  const double drum = 0.1, mu = 0.5, r = 0.0005;
  SceneDescription scene = open_scene({0, 0, -kG}, 0.15);
  const Material grain = make_material(1e4, 5e3, 0.3, 0.5);
  const Material wall = make_material(1e4, 5e3, 0.3, mu);
  scene.materials = {grain};
  WallDescription w = cylinder_wall(wall, {0, -0.05, 0}, {0, 1, 0}, drum, true);
  const double spin = 0.3;               // rad/s
  w.angular_velocity = {0, -spin, 0};  // the bottom moves towards +x: the box climbs the +x side
  w.pivot = w.point;
  scene.walls = {w};
  const double a = 0.010, b = 0.006, h = 0.0015;
  add_grain(scene, core::make_box_shape(a - 2 * r, b - 2 * r, h - 2 * r, r), kDensity, 0,
            {0, 0, resting_centre_z(drum, 0.5 * a, 0.5 * h, r)});
  SimulationSettings settings;
  auto built = make_step_engine(scene, settings);
  const double theory = std::atan(mu) * 180 / M_PI;
  double highest = 0, slip_angle = -1, carried = 0;
  const long chunk = 100;
  const long steps = static_cast<long>(1.8 / built.time_step);
  for (long n = 0; n < steps; n += chunk) {
    built.engine->advance(chunk);
    const HostState s = host_state(*built.engine);
    const double theta = std::atan2(s.position[0].x(), -s.position[0].z());
    // Speed along the drum's surface, up: while it sticks, omega times the
    // centre's distance from the axis.
    const double along = s.velocity[0].x() * std::cos(theta) + s.velocity[0].z() * std::sin(theta);
    const double sticking = spin * std::hypot(s.position[0].x(), s.position[0].z());
    carried = std::max(carried, along / sticking);
    // (beyond 10 degrees: the spin-up's ringing has died out by then)
    if (theta > 10 * M_PI / 180 && slip_angle < 0 && along < 0.99 * sticking) slip_angle = theta * 180 / M_PI;
    highest = std::max(highest, theta * 180 / M_PI);
  }
  EXPECT_GT(carried, 0.99);  // friction brings it up to the drum's speed
  EXPECT_NEAR(slip_angle, theory, 1.0) << "atan(mu) = " << theory << " degrees";
  EXPECT_GT(highest, slip_angle);  // then it slides back
}

// Spheres at rest inside a drum (at its bottom) and on top of a pillar (the
// outside of a horizontal cylinder, balanced exactly over its axis): each
// contact's normal is radial, so each sphere settles at the overlap m g / Kn
// of a plane (Kn of the wall's and the grain's springs in series). Criterion: within 1e-6 of it (relative) after damping, and the
// balanced sphere still over the axis to 1e-12 m.
TEST(CylinderWall, SpheresRestInADrumAndOnAPillarAtTheOverlapOfTheirWeight) {
  const double radius = 0.004, kn = 1e4, drum = 0.05, pillar = 0.01;
  const Material m = make_material(kn, 5e3, 0.2, 0.3);
  const double mass = 4.0 / 3.0 * M_PI * radius * radius * radius * kDensity;
  const double overlap = mass * kG / (0.5 * kn);  // the wall's and the grain's springs in series
  for (const bool inside : {true, false}) {
    SceneDescription scene = open_scene({0, 0, -kG}, 0.1);
    scene.materials = {m};
    scene.walls = {cylinder_wall(m, {0, 0, 0}, {0, 1, 0}, inside ? drum : pillar, inside)};
    const double surface = inside ? -drum : pillar;  // where the sphere's lowest point rests
    add_sphere(scene, {0, 0, surface + radius - overlap}, radius, kDensity);
    SimulationSettings settings;
    auto built = make_step_engine(scene, settings);
    built.engine->advance(static_cast<long>(0.3 / built.time_step));
    const HostState s = host_state(*built.engine);
    EXPECT_NEAR(surface - (s.position[0].z() - radius), overlap, 1e-6 * overlap) << (inside ? "drum" : "pillar");
    EXPECT_NEAR(s.position[0].x(), 0, 1e-12) << (inside ? "drum" : "pillar");
  }
}

// The schedule in closed form: still before the start, then moving at its
// velocity and spinning about its pivot, still after the stop; the pivot
// travels with the wall.
TEST(WallMotion, ThePoseAtATimeFollowsTheSchedule) {
  RigidWall plane;
  plane.point = {1, 0, 0};
  plane.normal = {0, 0, 1};
  WallMotionSegment seg;
  seg.start = 1;
  seg.stop = 3;
  seg.velocity = {0, 0, 0.5};
  seg.angular_velocity = {0, M_PI / 4, 0};
  seg.pivot = {0, 0, 0};
  const WallMotion motion{seg};
  const RigidWall before = wall_at(plane, motion, 0.5);
  EXPECT_FALSE(before.moving);
  EXPECT_EQ(before.point.x, 1);
  const RigidWall during = wall_at(plane, motion, 2);  // turned by pi/4 about y, lifted by 0.5
  EXPECT_TRUE(during.moving);
  EXPECT_NEAR(during.point.x, std::cos(M_PI / 4), 1e-15);
  EXPECT_NEAR(during.point.z, -std::sin(M_PI / 4) + 0.5, 1e-15);
  EXPECT_NEAR(during.pivot.z, 0.5, 1e-15);
  const Vec3 v = wall_velocity(during, during.point);  // 0.5 up plus omega x (point - pivot)
  EXPECT_NEAR(v.x, M_PI / 4 * (during.point.z - 0.5), 1e-15);
  EXPECT_NEAR(v.z, 0.5 - M_PI / 4 * during.point.x, 1e-15);
  const RigidWall after = wall_at(plane, motion, 10);
  EXPECT_FALSE(after.moving);
  EXPECT_NEAR(after.normal.x, 1, 1e-15);  // turned by pi/2 in all: the normal points along x
  EXPECT_NEAR(after.point.z, 0, 1e-15);   // (1, 0, 0) turned to (0, 0, -1), then lifted by 1
}

// A schedule from a scene description: the second segment's pivot is the
// first's carried by its translation (the pivot is a point of the wall), so
// a plane lifted by 0.5 m and then turned by pi/4 about y turns about the
// lifted pivot; between and after segments the wall is still.
TEST(WallMotion, AScheduleCarriesThePivotFromSegmentToSegment) {
  SceneDescription scene = open_scene({0, 0, 0}, 5.0);
  const Material m = make_material(1e4, 5e3, 0.3, 0.3);
  scene.materials = {m};
  WallDescription plane = base_wall(m, -4.0);
  plane.point = {1, 0, -4};
  plane.pivot = {0, 0, -4};
  WallSegmentDescription lift, turn;
  lift.start = 0;
  lift.stop = 1;
  lift.velocity = {0, 0, 0.5};
  turn.start = 2;
  turn.stop = 4;
  turn.angular_velocity = {0, M_PI / 8, 0};
  plane.schedule = {lift, turn};
  scene.walls = {plane};
  add_sphere(scene, {0, 0, 0}, 0.01, kDensity);
  auto built = make_step_engine(scene, SimulationSettings{});
  const RigidWall between = built.engine->walls_at_time(1.5)[0];
  EXPECT_FALSE(between.moving);
  EXPECT_NEAR(between.point.z, -3.5, 1e-15);
  const RigidWall turning = built.engine->walls_at_time(3.0)[0];  // pi/8 turned about (0, 0, -3.5)
  EXPECT_TRUE(turning.moving);
  EXPECT_NEAR(turning.pivot.z, -3.5, 1e-15);
  EXPECT_NEAR(turning.point.x, std::cos(M_PI / 8), 1e-14);
  EXPECT_NEAR(turning.point.z, -3.5 - std::sin(M_PI / 8), 1e-14);
  EXPECT_NEAR(turning.angular_velocity.y, M_PI / 8, 1e-15);
  const RigidWall after = built.engine->walls_at_time(10.0)[0];  // pi/4 in all
  EXPECT_FALSE(after.moving);
  EXPECT_NEAR(after.normal.x, std::sin(M_PI / 4), 1e-14);
  EXPECT_NEAR(after.normal.z, std::cos(M_PI / 4), 1e-14);
}

// A sphere resting on a base lifted by a two-segment schedule (2 cm/s for
// 50 ms, still for 20 ms, 1 cm/s for 30 ms) rides it: at rest between the
// segments it sits 1 mm higher, at the end 1.3 mm higher, each within 2 um
// (the bounces after each stop are damped out by then; the lift is 650 times
// that).
TEST(MovingWall, AScheduleLiftsARestingSphereSegmentBySegment) {
  const double radius = 0.005;
  SceneDescription scene = open_scene({0, 0, -kG}, 0.05);
  const Material m = make_material(1e4, 5e3, 0.3, 0.3);
  scene.materials = {m};
  WallDescription base = base_wall(m, -0.02);
  WallSegmentDescription first, second;
  first.start = 0.0;
  first.stop = 0.05;
  first.velocity = {0, 0, 0.02};
  second.start = 0.07;
  second.stop = 0.10;
  second.velocity = {0, 0, 0.01};
  base.schedule = {first, second};
  scene.walls = {base};
  const double mass = 4.0 / 3.0 * M_PI * radius * radius * radius * kDensity;
  const double z0 = -0.02 + radius - mass * kG / 1e4;
  add_sphere(scene, {0, 0, z0}, radius, kDensity);
  auto built = make_step_engine(scene, SimulationSettings{});
  const auto steps_to = [&](double t) { return static_cast<long>(std::llround(t / built.time_step)); };
  built.engine->advance(steps_to(0.069));
  EXPECT_NEAR(host_state(*built.engine).position[0].z(), z0 + 0.001, 2e-6);
  built.engine->advance(steps_to(0.15) - steps_to(0.069));
  EXPECT_NEAR(host_state(*built.engine).position[0].z(), z0 + 0.0013, 2e-6);
}

// A run with a moving wall stopped and resumed from its exported state (the
// wall's place comes from the step count it carries) is bitwise the
// uninterrupted run.
TEST(MovingWall, AResumedRunIsBitwiseTheUninterruptedOne) {
  auto scene_of = [] {
    SceneDescription scene = open_scene({0, 0, -kG}, 0.15);
    const Material m = make_material(1e4, 5e3, 0.3, 0.5);
    scene.materials = {m};
    WallDescription w = cylinder_wall(m, {0, -0.05, 0}, {0, 1, 0}, 0.1, true);
    w.angular_velocity = {0, 2.0, 0};
    w.pivot = w.point;
    w.motion_start = 0.002;
    scene.walls = {w};
    const double z = resting_centre_z(0.1, 0.003, 0.003, 0.0005);
    add_cube(scene, 0.006, 0.0005, {0, 0, z});
    add_cube(scene, 0.006, 0.0005, {0, 0, z + 0.0061});  // stacked: a grain pair too
    return scene;
  };
  const auto [a, b] = straight_and_resumed(scene_of, SimulationSettings{}, 1300, 1700);
  for (std::size_t i = 0; i < a.position.size(); ++i) {
    EXPECT_EQ(a.position[i], b.position[i]) << i;
    EXPECT_EQ(a.velocity[i], b.velocity[i]) << i;
  }
  // And the drum did carry the cubes.
  EXPECT_GT(std::fabs(a.position[0].x()), 1e-4);
}

// The load the grains put on a wall: at rest on the base, the force is
// their weight and its torque about the wall's point is their weights'
// moment about it, for spheres and for cubes (one stacked on another).
// Criterion: both within 1e-5 of the weights' (relative) after 0.5 s (the
// tangential springs have no dashpot and still ring at about 1e-6 of it).
TEST(WallLoad, AtRestTheBaseCarriesTheWeightAndItsMoment) {
  const Material m = make_material(1e4, 5e3, 0.2, 0.4);
  for (const bool spheres : {true, false}) {
    SceneDescription scene = open_scene({0, 0, -kG}, 0.1);
    scene.materials = {m};
    WallDescription base = base_wall(m);
    base.point = {0.01, -0.02, 0};  // the torque is about it
    scene.walls = {base};
    if (spheres) {
      add_sphere(scene, {0.01, 0.005, 0.003}, 0.003, kDensity);
      add_sphere(scene, {-0.02, 0.015, 0.002}, 0.002, kDensity);
      add_sphere(scene, {0.03, -0.01, 0.004}, 0.004, kDensity);
    } else {
      add_cube(scene, 0.006, 0.0005, {0.01, 0.005, 0.003});
      add_cube(scene, 0.006, 0.0005, {0.0105, 0.0052, 0.0091});
      add_cube(scene, 0.004, 0.0005, {-0.02, 0.015, 0.002});
    }
    SimulationSettings settings;
    settings.record_wall_loads = true;
    auto built = make_step_engine(scene, settings);
    built.engine->advance(static_cast<long>(0.5 / built.time_step));
    const std::vector<WallLoad> loads = built.engine->wall_loads();
    ASSERT_EQ(loads.size(), 1u);
    const HostState s = host_state(*built.engine);
    Eigen::Vector3d weight(0, 0, 0), moment(0, 0, 0);
    const Eigen::Vector3d p(base.point[0], base.point[1], base.point[2]);
    for (std::size_t i = 0; i < scene.grains.size(); ++i) {
      const Eigen::Vector3d w(0, 0, -scene.grains[i].mass * kG);
      weight += w;
      moment += (s.position[i] - p).cross(w);
    }
    const Eigen::Vector3d force(loads[0].force.x, loads[0].force.y, loads[0].force.z);
    const Eigen::Vector3d torque(loads[0].torque.x, loads[0].torque.y, loads[0].torque.z);
    EXPECT_LT((force - weight).norm(), 1e-5 * weight.norm()) << (spheres ? "spheres " : "cubes ") << force.transpose();
    EXPECT_LT((torque - moment).norm(), 1e-5 * moment.norm()) << (spheres ? "spheres " : "cubes ") << torque.transpose()
                                                               << " against " << moment.transpose();
  }
}

}  // namespace
}  // namespace talus::test
