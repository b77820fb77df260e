// The one pipeline from a scene description to the step (core/simulation.hpp):
// the shape family follows the shapes, one validation holds every family to
// the same rules, grains and materials reach the device unchanged.
#include "core/scene_description.hpp"
#include "core/simulation.hpp"
#include "io/engine_setup.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

namespace talus::test {
namespace {

Material glass() {
  Material m;
  m.normal_stiffness = 1e4;
  m.tangential_stiffness = 5e3;
  m.damping_ratio = damping_ratio_from_restitution(0.5);
  m.friction = 0.3;
  return m;
}

SceneDescription spheres_on_a_base() {
  SceneDescription s;
  s.domain_lo = {-0.1, -0.1, -0.1};
  s.domain_hi = {0.1, 0.1, 0.1};
  s.materials = {glass()};
  WallDescription base;
  base.material = glass();
  s.walls = {base};
  add_sphere(s, {0, 0, 0.001}, 0.001, 2500);
  add_sphere(s, {0.003, 0, 0.001}, 0.001, 2500);
  add_sphere(s, {0.008, 0, 0.002}, 0.002, 2500);
  return s;
}

std::string family_of(const BuiltStep& b) {
  const std::string name = b.engine->physics_name();
  return name.substr(0, name.find('+'));
}

TEST(StepPipeline, SpheresOnlyTakeTheSphereFamily) {
  const SceneDescription s = spheres_on_a_base();
  EXPECT_EQ(s.shapes.size(), 2u);  // consecutive spheres of one radius share a shape
  const BuiltStep b = make_step_engine(s, {});
  EXPECT_FALSE(b.physics.polyhedra);
  EXPECT_EQ(family_of(b), "spheres");
  EXPECT_TRUE(b.physics.friction && b.physics.damping && b.physics.walls);
}

TEST(StepPipeline, OnePolyhedronPutsEveryGrainOnThePolyhedralStep) {
  SceneDescription s = spheres_on_a_base();
  add_grain(s, core::make_box_shape(0.004, 0.004, 0.004, 0.0005), 2500, 0, {-0.01, 0, 0.003});
  const BuiltStep b = make_step_engine(s, {});
  EXPECT_TRUE(b.physics.polyhedra);
  EXPECT_EQ(family_of(b), "polyhedra");
}

TEST(StepPipeline, GrainStateTakesTheBoundingRadiusOfTheShape) {
  SceneDescription s = spheres_on_a_base();
  add_grain(s, core::make_box_shape(0.004, 0.002, 0.002, 0.0005), 2500, 0, {-0.01, 0, 0.003});
  const GrainState state = make_grain_state(s);
  auto radius = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), state.bounding_radius);
  EXPECT_EQ(radius(0), 0.001);  // a sphere's point core: exactly its radius
  EXPECT_EQ(radius(2), 0.002);
  EXPECT_EQ(radius(3), core::bounding_radius(s.shapes[s.grains[3].shape_id]));
  EXPECT_NEAR(radius(3), std::sqrt(0.002 * 0.002 + 2 * 0.001 * 0.001) + 0.0005, 1e-15);
}

// One validation for every family: checks the sphere path once lacked.
TEST(StepPipeline, EveryFamilyIsValidatedAlike) {
  for (const bool polyhedra : {false, true}) {
    SCOPED_TRACE(polyhedra ? "polyhedra" : "spheres");
    SceneDescription s = spheres_on_a_base();
    if (polyhedra) add_grain(s, core::make_box_shape(0.004, 0.004, 0.004, 0.0005), 2500, 0, {-0.01, 0, 0.003});
    SceneDescription bad = s;
    bad.skin = std::numeric_limits<double>::infinity();
    EXPECT_THROW(make_step_engine(bad, {}), std::invalid_argument);
    bad = s;
    bad.walls[0].normal = {0, std::nan(""), 1};
    EXPECT_THROW(make_step_engine(bad, {}), std::invalid_argument);
    bad = s;
    bad.grains[1].shape_id = 7;
    EXPECT_THROW(make_step_engine(bad, {}), std::invalid_argument);
    bad = s;
    bad.grains[0].mass = std::numeric_limits<double>::infinity();
    EXPECT_THROW(make_step_engine(bad, {}), std::invalid_argument);
    SimulationSettings above;
    above.time_step = 1;  // far above the stability limit
    EXPECT_THROW(make_step_engine(s, above), std::invalid_argument);
  }
}

// A scene's damping ratio reaches the pair law as given (no trip through a
// restitution), and a restitution becomes its damping ratio once.
TEST(StepPipeline, DampingRatioReachesThePairLawUnchanged) {
  io::Material given;
  given.normal_stiffness = 1e4;
  given.damping_ratio = 0.3;
  EXPECT_EQ(io::engine_material(given).damping_ratio, 0.3);
  io::Material from_e;
  from_e.normal_stiffness = 1e4;
  from_e.restitution = 0.2;
  EXPECT_EQ(io::engine_material(from_e).damping_ratio, damping_ratio_from_restitution(0.2));
  const MaterialTable table({io::engine_material(given)}, {io::engine_material(from_e)});
  auto gg = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), table.grain_grain);
  auto wg = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), table.wall_grain);
  EXPECT_EQ(gg(0, 0).damping_ratio, 0.3);
  EXPECT_EQ(wg(0, 0).damping_ratio, damping_ratio_from_restitution(0.2));  // the wall's own
  // e = exp(-pi zeta / sqrt(1 - zeta^2)) inverted.
  const double zeta = damping_ratio_from_restitution(0.2);
  EXPECT_NEAR(std::exp(-kPi * zeta / std::sqrt(1 - zeta * zeta)), 0.2, 1e-15);
}

}  // namespace
}  // namespace talus::test
