#include "core/polyhedral_grains.hpp"

#include <kernels/binning.hpp>
#include <kernels/pair_list.hpp>
#include <kernels/polyhedral/feature_pair_contact.hpp>
#include <kernels/polyhedral/world_frame.hpp>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace talus {

namespace {
Vec3 to_vec(const Array3& a) { return {a[0], a[1], a[2]}; }
}  // namespace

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

ShapeTable make_shape_table(const SceneDescription& scene) {
  std::vector<ShapeCoreInput> cores;
  cores.reserve(scene.shapes.size());
  for (const auto& s : scene.shapes) cores.push_back(to_shape_core_input(s));
  return build_shape_table(cores);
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
      "talus::polyhedral::census::count", Kokkos::RangePolicy<ExecSpace>(0, list.pair_count), KOKKOS_LAMBDA(const int k) {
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

FeaturePairCensus census_feature_pairs(const SceneDescription& scene, const GrainState& state) {
  validate_scene(scene);
  const ShapeTable t = make_shape_table(scene);
  const Real skin = scene.skin > 0 ? scene.skin : core::default_skin(scene.shapes);
  Real r_max = 0;
  for (const auto& s : scene.shapes) r_max = std::max(r_max, core::bounding_radius(s));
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
