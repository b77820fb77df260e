#pragma once
// Shared set-ups of the polyhedral step tests: rounded cubes placed in the
// world, materials, and host copies of the state after a step.
#include "core/polyhedral_grains.hpp"
#include "core/simulation.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cmath>
#include <memory>
#include <vector>

namespace talus::test {

constexpr double kDensity = 2650;  // kg/m^3

inline Material make_material(double kn, double kt, double e, double mu) {
  Material m;
  m.normal_stiffness = kn;
  m.tangential_stiffness = kt;
  m.damping_ratio = damping_ratio_from_restitution(e);
  m.friction = mu;
  return m;
}

inline SceneDescription open_scene(const Array3& gravity = {0, 0, 0}, double half_extent = 0.1) {
  SceneDescription s;
  s.gravity = gravity;
  s.domain_lo = {-half_extent, -half_extent, -half_extent};
  s.domain_hi = {half_extent, half_extent, half_extent};
  return s;
}

inline std::array<double, 4> to_array(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }

// A rounded cube of outer edge `edge` (core edge - 2 r), axis-aligned in its
// own coordinates, centred at `centre` and rotated by `rotation`.
inline int add_cube(SceneDescription& scene, double edge, double r, const Eigen::Vector3d& centre,
                    const Eigen::Quaterniond& rotation = Eigen::Quaterniond::Identity(), int material = 0,
                    double density = kDensity) {
  const double core = edge - 2 * r;
  return add_grain(scene, core::make_box_shape(core, core, core, r), density, material,
                              {centre.x(), centre.y(), centre.z()}, to_array(rotation));
}

inline WallDescription base_wall(const Material& m, double height = 0) {
  WallDescription w;
  w.point = {0, 0, height};
  w.normal = {0, 0, 1};
  w.material = m;
  return w;
}

struct HostState {
  std::vector<Eigen::Vector3d> position, velocity, force, torque;
  std::vector<Eigen::Quaterniond> orientation;
};

inline HostState host_state(const StepEngine& engine) {
  const GrainState& s = engine.state();
  auto p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.position);
  auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.velocity);
  auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.force);
  auto t = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.torque);
  auto q = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.orientation);
  HostState h;
  auto e = [](const Vec3& a) { return Eigen::Vector3d(a.x, a.y, a.z); };
  for (int i = 0; i < s.count; ++i) {
    h.position.push_back(e(p(i)));
    h.velocity.push_back(e(v(i)));
    h.force.push_back(e(f(i)));
    h.torque.push_back(e(t(i)));
    h.orientation.push_back(Eigen::Quaterniond(q(i).w, q(i).x, q(i).y, q(i).z));
  }
  return h;
}

// The state after first + rest steps in one go, and after `first` steps, an
// export, an import into a step built afresh and `rest` more: a resume,
// which must give the first bit for bit.
struct StraightAndResumed {
  HostState straight, resumed;
};
template <class SceneOf>
StraightAndResumed straight_and_resumed(const SceneOf& scene_of, const SimulationSettings& settings, long first,
                                        long rest) {
  auto straight = make_step_engine(scene_of(), settings);
  straight.engine->advance(first + rest);
  auto before = make_step_engine(scene_of(), settings);
  before.engine->advance(first);
  const EngineState half = before.engine->export_state();
  auto after = make_step_engine(scene_of(), settings);
  after.engine->import_state(half);
  after.engine->advance(rest);
  return {host_state(*straight.engine), host_state(*after.engine)};
}

// World positions of a scene grain's core vertices (host, from the scene).
inline std::vector<Eigen::Vector3d> world_vertices(const SceneDescription& scene, int grain) {
  const auto& g = scene.grains[grain];
  const Eigen::Quaterniond q(g.orientation[0], g.orientation[1], g.orientation[2], g.orientation[3]);
  const Eigen::Vector3d x(g.position[0], g.position[1], g.position[2]);
  std::vector<Eigen::Vector3d> out;
  for (const auto& v : scene.shapes[g.shape_id].vertices) out.push_back(x + q * v);
  return out;
}

inline Eigen::Vector3d centre_of(const SceneDescription& scene, int grain) {
  const auto& p = scene.grains[grain].position;
  return {p[0], p[1], p[2]};
}

// Moves a grain rigidly by `shift`.
inline void translate(SceneDescription& scene, int grain, const Eigen::Vector3d& shift) {
  for (int a = 0; a < 3; ++a) scene.grains[grain].position[a] += shift[a];
}

}  // namespace talus::test
