#include "core/polyhedral_grains.hpp"

#include "core/mass_properties.hpp"

#include <kernels/binning.hpp>
#include <kernels/pair_list.hpp>
#include <kernels/step_variants.hpp>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace talus {

ShapeCoreInput to_shape_core_input(const core::Shape& body_shape) {
  if (!(body_shape.sphero_radius > 0))
    throw std::invalid_argument("to_shape_core_input: the polyhedral step needs a sphero-radius > 0 (got " +
                                std::to_string(body_shape.sphero_radius) + " m); dilate the core");
  ShapeCoreInput in;
  in.sphero_radius = body_shape.sphero_radius;
  for (const auto& v : body_shape.vertices) in.vertices.push_back({v.x(), v.y(), v.z()});
  in.edges = body_shape.edges;
  for (const auto& f : body_shape.faces) in.faces.push_back(f.loop);
  return in;
}

namespace {

bool finite3(const Array3& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); }
Vec3 to_vec(const Array3& a) { return {a[0], a[1], a[2]}; }
Array3 to_array(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

double core_radius(const core::Shape& s) {
  double r = 0;
  for (const auto& v : s.vertices) r = std::max(r, v.norm());
  return r;
}

void validate_scene(const PolyhedralScene& scene) {
  if (scene.grains.empty()) throw std::invalid_argument("polyhedral scene has no grains");
  if (scene.shapes.empty()) throw std::invalid_argument("polyhedral scene has no shapes");
  if (scene.materials.empty()) throw std::invalid_argument("polyhedral scene has no grain material");
  for (std::size_t m = 0; m < scene.materials.size(); ++m)
    validate_material(scene.materials[m], "grain material " + std::to_string(m));
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const auto& wall = scene.walls[w];
    validate_material(wall.material, "wall " + std::to_string(w));
    const double len = std::sqrt(wall.normal[0] * wall.normal[0] + wall.normal[1] * wall.normal[1] +
                                 wall.normal[2] * wall.normal[2]);
    if (!(len > 0) || !finite3(wall.point) || !finite3(wall.normal))
      throw std::invalid_argument("wall " + std::to_string(w) + ": needs a finite point and a non-zero normal");
  }
  if (!finite3(scene.gravity)) throw std::invalid_argument("gravity must be finite");
  for (int a = 0; a < 3; ++a)
    if (!(scene.domain_hi[a] > scene.domain_lo[a]))
      throw std::invalid_argument("domain: upper corner must exceed the lower corner on every axis (set domain_lo/hi)");
  if (!(scene.skin >= 0) || !std::isfinite(scene.skin))
    throw std::invalid_argument("skin must be finite and >= 0 (0 selects the default)");
  const int n_shapes = static_cast<int>(scene.shapes.size());
  for (std::size_t i = 0; i < scene.grains.size(); ++i) {
    const auto& g = scene.grains[i];
    const std::string what = "grain " + std::to_string(i);
    if (g.shape_id < 0 || g.shape_id >= n_shapes)
      throw std::invalid_argument(what + ": shape id " + std::to_string(g.shape_id) + " is not one of the " +
                                  std::to_string(n_shapes) + " shapes");
    if (!(g.mass > 0)) throw std::invalid_argument(what + ": mass must be > 0");
    for (double I : g.principal_inertia)
      if (!(I > 0)) throw std::invalid_argument(what + ": principal inertia must be > 0");
    if (g.material_id < 0 || g.material_id >= static_cast<int>(scene.materials.size()))
      throw std::invalid_argument(what + ": material id " + std::to_string(g.material_id) + " is not one of the " +
                                  std::to_string(scene.materials.size()) + " materials");
    const auto& q = g.orientation;
    const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(std::fabs(qn - 1) < 1e-6)) throw std::invalid_argument(what + ": orientation is not a unit quaternion");
    if (!finite3(g.position) || !finite3(g.velocity) || !finite3(g.angular_velocity))
      throw std::invalid_argument(what + ": position and velocities must be finite");
    for (int a = 0; a < 3; ++a)
      if (g.position[a] < scene.domain_lo[a] || g.position[a] > scene.domain_hi[a])
        throw std::invalid_argument(what + ": centre lies outside the domain; enlarge domain_lo/domain_hi");
  }
}

double default_skin(const PolyhedralScene& scene) {
  double r = 0;
  for (const auto& s : scene.shapes) r = std::max(r, core_radius(s) + s.sphero_radius);
  return 0.1 * r;
}

}  // namespace

GrainState make_polyhedral_grain_state(const PolyhedralScene& scene) {
  validate_scene(scene);
  std::vector<double> bounding(scene.shapes.size());
  for (std::size_t s = 0; s < scene.shapes.size(); ++s)
    bounding[s] = core_radius(scene.shapes[s]) + scene.shapes[s].sphero_radius;
  std::vector<GrainDescription> grains;
  grains.reserve(scene.grains.size());
  for (const auto& g : scene.grains)
    grains.push_back({g.position, g.velocity, g.angular_velocity, g.orientation, g.mass, g.principal_inertia,
                      bounding[g.shape_id], g.shape_id, g.material_id});
  return make_grain_state(grains);
}

namespace {

// Counts listed feature pairs (and exact tests) and those that touch.
struct CensusVisitor {
  const ShapeTable& t;
  const GrainPose& gi;
  const GrainPose& gj;
  FeaturePairCounter& counter;
  int& touching;
  int& within_reach;
  KOKKOS_INLINE_FUNCTION void exact_test() const { counter.exact_test(); }
  KOKKOS_INLINE_FUNCTION void operator()(FeaturePairId id, const FeaturePairGeometry& g) const {
    counter(id, g);
    if (feature_pair_contact(t, gi, gj, id).overlap > 0) ++touching;
    if (g.separation <= t.sphero_radius(gi.shape) + t.sphero_radius(gj.shape)) ++within_reach;
  }
};

// Per candidate pair: feature pairs listed, exact tests, contacts.
void count_listing(const GrainState& s, const ShapeTable& t, const PairList& list, Real margin,
                   const DeviceView<int*>& listed, const DeviceView<int*>& tests, const DeviceView<int*>& contacts,
                   const DeviceView<int*>& near) {
  auto first = list.first;
  auto second = list.second;
  Kokkos::parallel_for(
      "talus::feature_pair_census", Kokkos::RangePolicy<ExecSpace>(0, list.pair_count), KOKKOS_LAMBDA(const int k) {
        const GrainPose gi = grain_pose(s, first(k)), gj = grain_pose(s, second(k));
        FeaturePairCounter counter;
        int touching = 0, within_reach = 0;
        CensusVisitor visit{t, gi, gj, counter, touching, within_reach};
        for_each_feature_pair(t, gi, gj, margin, visit);
        listed(k) = counter.listed;
        tests(k) = counter.exact_tests;
        contacts(k) = touching;
        near(k) = within_reach;
      });
}

}  // namespace

int add_polyhedral_grain(PolyhedralScene& scene, const core::Shape& shape, double density, int material_id,
                         const Array3& position, const std::array<double, 4>& orientation) {
  if (!(density > 0) || !std::isfinite(density)) throw std::invalid_argument("add_polyhedral_grain: density must be > 0");
  const Eigen::Quaterniond placement =
      Eigen::Quaterniond(orientation[0], orientation[1], orientation[2], orientation[3]).normalized();
  const core::BodyFrameShape body = core::to_body_frame(shape);
  const Eigen::Vector3d offset(position[0], position[1], position[2]);
  const Eigen::Quaterniond q = (placement * body.orientation).normalized();
  PolyhedralGrainDescription g;
  g.shape_id = static_cast<int>(scene.shapes.size());
  g.position = to_array(offset + placement * body.position);
  g.orientation = {q.w(), q.x(), q.y(), q.z()};
  g.mass = density * body.mass.volume;
  g.principal_inertia = to_array(density * body.mass.principal_moments);
  g.material_id = material_id;
  scene.shapes.push_back(body.shape);
  scene.grains.push_back(g);
  return static_cast<int>(scene.grains.size()) - 1;
}

void add_voronoi_packing(PolyhedralScene& scene, const core::Packing& packing, double density, int material_id) {
  if (!(density > 0) || !std::isfinite(density)) throw std::invalid_argument("add_voronoi_packing: density must be > 0");
  for (const core::Grain& grain : packing.grains) {
    PolyhedralGrainDescription g;
    g.shape_id = static_cast<int>(scene.shapes.size());
    g.position = to_array(grain.position);
    const Eigen::Quaterniond q = grain.orientation.normalized();
    g.orientation = {q.w(), q.x(), q.y(), q.z()};
    g.mass = density * grain.mass.volume;
    g.principal_inertia = to_array(density * grain.mass.principal_moments);
    g.material_id = material_id;
    scene.shapes.push_back(grain.shape);
    scene.grains.push_back(g);
  }
}

double polyhedral_stability_limit(const PolyhedralScene& scene) {
  validate_scene(scene);
  double m_min = scene.grains.front().mass;
  for (const auto& g : scene.grains) m_min = std::min(m_min, g.mass);
  return stability_limit(scene.materials, scene.walls, m_min);
}

ShapeTable make_shape_table(const PolyhedralScene& scene) {
  std::vector<ShapeCoreInput> cores;
  cores.reserve(scene.shapes.size());
  for (const auto& s : scene.shapes) cores.push_back(to_shape_core_input(s));
  return build_shape_table(cores);
}

std::unique_ptr<StepEngine> make_polyhedral_step(const PolyhedralScene& scene, const PolyhedralStepSettings& settings) {
  validate_scene(scene);
  if (!(settings.pairs_per_grain > 0)) throw std::invalid_argument("pairs_per_grain must be > 0");
  if (!(settings.feature_pairs_per_grain > 0)) throw std::invalid_argument("feature_pairs_per_grain must be > 0");
  const double limit = polyhedral_stability_limit(scene);
  if (!(settings.time_step > 0) || !std::isfinite(settings.time_step))
    throw std::invalid_argument("time_step must be > 0 (the stability limit of this scene is " +
                                std::to_string(limit) + " s)");
  if (settings.time_step > limit) {
    std::ostringstream why;
    why << "time step " << settings.time_step << " s is above the stability limit " << limit
        << " s of the scene's stiffest and lightest contact; give at most that";
    throw std::invalid_argument(why.str());
  }
  const long n = static_cast<long>(scene.grains.size());
  const long pair_capacity = settings.pairs_per_grain * n, feature_capacity = settings.feature_pairs_per_grain * n;
  if (pair_capacity > (1L << 31) - 2 || feature_capacity > (1L << 31) - 2)
    throw std::invalid_argument("pairs_per_grain or feature_pairs_per_grain x grains exceeds 2^31 slots");

  PolyhedralSetup setup;
  setup.shapes = make_shape_table(scene);
  setup.feature_pair_capacity = static_cast<int>(feature_capacity);
  setup.margin = scene.skin > 0 ? scene.skin : default_skin(scene);
  setup.skip_by_clearance = settings.skip_by_clearance;
  setup.parallelism = settings.parallelism;

  std::vector<PlaneWall> walls;
  std::vector<Material> wall_materials;
  for (const auto& w : scene.walls) {
    const Vec3 normal = to_vec(w.normal);
    walls.push_back({to_vec(w.point), normal / norm(normal)});
    wall_materials.push_back(w.material);
  }
  StepSettings step;
  step.dt = settings.time_step;
  step.skin = setup.margin;
  step.gravity = to_vec(scene.gravity);
  step.domain_lo = to_vec(scene.domain_lo);
  step.domain_hi = to_vec(scene.domain_hi);
  step.pair_capacity = static_cast<int>(pair_capacity);

  auto frictional = [](const Material& m) { return m.friction > 0 && m.tangential_stiffness > 0; };
  auto damped = [](const Material& m) { return m.restitution < 1; };
  bool friction = false, damping = false;
  for (const auto& m : scene.materials) friction = friction || frictional(m), damping = damping || damped(m);
  for (const auto& m : wall_materials) friction = friction || frictional(m), damping = damping || damped(m);
  const PolyhedralSetupScope scope(setup);
  return make_step_variant<PolyhedronFamily>({friction, damping, !walls.empty(), settings.track_energy},
                                             make_polyhedral_grain_state(scene), walls,
                                             MaterialTable(scene.materials, wall_materials), step);
}

FeaturePairCensus census_feature_pairs(const PolyhedralScene& scene, const GrainState& state) {
  validate_scene(scene);
  const ShapeTable t = make_shape_table(scene);
  const Real skin = scene.skin > 0 ? scene.skin : default_skin(scene);
  Real r_max = 0;
  for (const auto& s : scene.shapes) r_max = std::max(r_max, core_radius(s) + s.sphero_radius);
  CellBins bins(make_grid_spec(to_vec(scene.domain_lo), to_vec(scene.domain_hi), 2 * r_max + skin), state.count);
  if (bin_grains(state.position, bins) >= 0)
    throw std::runtime_error("census_feature_pairs: a grain lies outside the scene's domain");
  // Candidate pairs: count first, then a list of the exact size.
  PairList probe(state.count, 1);
  const int needed = build_pair_list(bins, state.position, state.bounding_radius, skin, probe);
  PairList list(state.count, std::max(needed, 1));
  build_pair_list(bins, state.position, state.bounding_radius, skin, list);
  DeviceView<int*> listed("census_listed", list.pair_count), tests("census_tests", list.pair_count),
      contacts("census_contacts", list.pair_count), near("census_within_reach", list.pair_count);
  count_listing(state, t, list, skin, listed, tests, contacts, near);
  auto h_listed = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), listed);
  auto h_tests = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), tests);
  auto h_contacts = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), contacts);
  auto h_near = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), near);
  FeaturePairCensus c;
  c.candidate_pairs = list.pair_count;
  for (int k = 0; k < list.pair_count; ++k) {
    c.listed += h_listed(k);
    c.exact_tests += h_tests(k);
    c.contacts += h_contacts(k);
    c.within_reach += h_near(k);
    if (h_contacts(k) > 0) {
      ++c.touching_pairs;
      c.listed_in_touching += h_listed(k);
    }
  }
  return c;
}

}  // namespace talus
