// Tangential history of polyhedral contacts, on PolyhedralContacts directly:
// kept across relistings (rotation-triggered and candidate pair rebuilds),
// handed over when a contact passes from one feature pair to another of the
// same grain pair, and a full feature pair buffer is an error that states
// the size needed.
//
// Set-up: an axis-aligned rounded cube (grain 0) and a cube standing on a
// corner (grain 1) whose lowest core vertex is over grain 0's top face, at
// core distance 2 r - delta. Evaluations use history_dt = 0, so xi changes
// only by what is tested (carry, hand-over, projection on the tangent plane).
#include "polyhedra_helpers.hpp"

#include <kernels/binning.hpp>
#include <kernels/polyhedral/polyhedral_contacts.hpp>
#include <kernels/pair_list.hpp>

#include <gtest/gtest.h>

#include <string>
#include <utility>

namespace talus::test {
namespace {

constexpr double kEdge = 0.01, kR = 0.0005, kHalf = kEdge / 2 - kR;
constexpr double kDelta = 1e-5, kMargin = 1e-4;
using Physics = PhysicsPolicy<true, false, false, false, PolyhedronFamily>;

Eigen::Quaterniond corner_down() {
  return Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX())) *
         Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(0, 0, -1));
}

SceneDescription corner_on_face(double x, double y) {
  SceneDescription scene = open_scene();
  const double kn = 1e4;
  scene.materials = {make_material(kn, 0.5 * kn, 1, 0.5)};
  scene.skin = kMargin;
  add_cube(scene, kEdge, kR, {0, 0, 0});
  const int corner = add_cube(scene, kEdge, kR, {0, 0, 0.03}, corner_down());
  Eigen::Vector3d low = world_vertices(scene, corner).front();
  for (const auto& v : world_vertices(scene, corner))
    if (v.z() < low.z()) low = v;
  translate(scene, corner, Eigen::Vector3d(x, y, kHalf + 2 * kR - kDelta) - low);
  return scene;
}

PairList candidate_pairs(const GrainState& s, const SceneDescription& scene) {
  CellBins bins(make_grid_spec({-0.1, -0.1, -0.1}, {0.1, 0.1, 0.1}, 0.03), s.count);
  EXPECT_LT(bin_grains(s.position, bins), 0);
  PairList list(s.count, 4);
  EXPECT_EQ(build_pair_list(bins, s.position, s.bounding_radius, scene.skin, list), 1);
  return list;
}

// The system under test with its inputs.
struct Fixture {
  SceneDescription scene;
  GrainState s;
  MaterialTable table;
  PairList list;
  std::unique_ptr<PolyhedralContacts<Physics>> contacts;

  explicit Fixture(SceneDescription sc, GrainPairParallelism parallelism = default_grain_pair_parallelism(),
                   bool skip_by_clearance = true)
      : scene(std::move(sc)), s(make_grain_state(scene)), table(scene.materials, {}),
        list(candidate_pairs(s, scene)) {
    PolyhedralSetup setup;
    setup.parallelism = parallelism;
    setup.skip_by_clearance = skip_by_clearance;
    setup.shapes = make_shape_table(scene);
    setup.feature_pair_capacity = 2000;
    setup.margin = scene.skin;
    contacts = std::make_unique<PolyhedralContacts<Physics>>(s, 4, std::vector<RigidWall>{}, setup);
    const PairList none(s.count, 4);
    EXPECT_TRUE(contacts->on_rebuild(none, list).ok);
  }

  void evaluate() { contacts->evaluate(s, list, table, 0, 0); }

  struct Touching {
    int slot;
    FeatureKind kind;
    Vec3 xi;
  };
  // The touching feature pairs (slots in list order).
  std::vector<Touching> touching() const {
    const FeaturePairList& fp = contacts->feature_pairs();
    auto ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), fp.id);
    auto touch = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), fp.touching);
    std::vector<Touching> out;
    for (int m = 0; m < fp.count; ++m)
      if (touch(m)) out.push_back({m, feature_pair_kind(ids(m)), xi_at(m)});
    return out;
  }
  // Whether the entry in list slot `slot` holds a spring record.
  bool has_record(int slot) const {
    const FeaturePairList& fp = contacts->feature_pairs();
    auto pair_of = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), fp.pair_of);
    auto ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), fp.id);
    auto records = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), fp.springs.id);
    for (int r = 0; r < static_cast<int>(records.extent(1)); ++r)
      if (records(pair_of(slot), r) == ids(slot)) return true;
    return false;
  }
  // The spring record of the entry in list slot `slot` (it must touch).
  std::pair<int, int> record_of(int slot) const {
    const FeaturePairList& fp = contacts->feature_pairs();
    auto pair_of = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), fp.pair_of);
    auto ids = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), fp.id);
    auto records = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), fp.springs.id);
    const int k = pair_of(slot);
    for (int r = 0; r < static_cast<int>(records.extent(1)); ++r)
      if (records(k, r) == ids(slot)) return {k, r};
    ADD_FAILURE() << "list slot " << slot << " has no spring record";
    return {k, 0};
  }
  Vec3 xi_at(int slot) const {
    const auto [k, r] = record_of(slot);
    Vec3 v;
    Kokkos::deep_copy(v, Kokkos::subview(contacts->feature_pairs().springs.xi, k, r));
    return v;
  }
  void set_xi(int slot, const Vec3& v) {
    const auto [k, r] = record_of(slot);
    Kokkos::deep_copy(Kokkos::subview(contacts->feature_pairs().springs.xi, k, r), v);
  }
  void move_grain(int i, const Vec3& shift, const Quat& turn = {1, 0, 0, 0}) {
    auto p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.position);
    auto q = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), s.orientation);
    p(i) += shift;
    q(i) = normalized(turn * q(i));
    Kokkos::deep_copy(s.position, p);
    Kokkos::deep_copy(s.orientation, q);
  }
};

void expect_vec_eq(const Vec3& a, const Vec3& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(FeatureHistory, HandedOverWhenACornerSlidesOverAnEdge) {
  const double eps = 1e-6;
  Fixture f(corner_on_face(kHalf - eps, 0.0003));
  f.evaluate();
  auto before = f.touching();
  ASSERT_EQ(before.size(), 1u);
  EXPECT_EQ(before[0].kind, FeatureKind::FaceVertex);  // face of grain 0, corner of grain 1
  const Vec3 xi{0, 1e-7, 0};                           // along the edge: tangent before and after
  f.set_xi(before[0].slot, xi);
  // Slide the corner 2 eps along x, past the face's edge x = h: the contact
  // now belongs to (edge of grain 0, corner of grain 1).
  f.move_grain(1, {2 * eps, 0, 0});
  f.evaluate();
  auto after = f.touching();
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].kind, FeatureKind::EdgeVertex);
  expect_vec_eq(after[0].xi, xi, 1e-20);
  EXPECT_FALSE(f.has_record(before[0].slot));  // the ended pair forgot it
  // And back: the vertex–face pair takes it again.
  f.move_grain(1, {-2 * eps, 0, 0});
  f.evaluate();
  auto back = f.touching();
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].slot, before[0].slot);
  expect_vec_eq(back[0].xi, xi, 1e-20);
}

TEST(FeatureHistory, KeptWhenRotationAloneTriggersARelisting) {
  Fixture f(corner_on_face(0.0005, 0.0003));
  f.evaluate();
  ASSERT_EQ(f.contacts->work().feature_listings, 1);
  auto before = f.touching();
  ASSERT_EQ(before.size(), 1u);
  const Vec3 xi{2e-7, -1e-7, 0};
  f.set_xi(before[0].slot, xi);
  // Turn the lower cube about its vertical axis (its centre does not move,
  // the contact stays on the same face): the corners move by
  // 2 sin(theta / 2) core_radius ~ 1.6e-4 m > margin / 2, so the feature
  // pairs are listed again; the contact's history is matched by its id.
  const double theta = 0.02;
  f.move_grain(0, {0, 0, 0}, {std::cos(theta / 2), 0, 0, std::sin(theta / 2)});
  f.evaluate();
  EXPECT_EQ(f.contacts->work().feature_listings, 2);
  auto after = f.touching();
  ASSERT_EQ(after.size(), 1u);
  EXPECT_EQ(after[0].kind, before[0].kind);
  expect_vec_eq(after[0].xi, xi, 1e-20);
  // A turn below the bound does not relist.
  f.move_grain(0, {0, 0, 0}, {std::cos(1e-4), 0, 0, std::sin(1e-4)});
  f.evaluate();
  EXPECT_EQ(f.contacts->work().feature_listings, 2);
}

// A contact that opens in the step of a relisting: the listing finds its
// feature pair already r_i + r_j apart (clearance > 0 at P = 0), so the skip
// proves it apart, yet its end must be evaluated (touching flag cleared, xi
// forgotten). Both parallelisms end it; the team path only because its scan
// lists every entry still flagged touching (docs/polyhedral_step.md).
TEST(FeatureHistory, ContactOpeningAtARelistingEndsInBothParallelisms) {
  for (const GrainPairParallelism parallelism :
       {GrainPairParallelism::ThreadPerPair, GrainPairParallelism::TeamPerPair}) {
    SCOPED_TRACE(parallelism == GrainPairParallelism::TeamPerPair ? "team per grain pair" : "thread per grain pair");
    Fixture f(corner_on_face(0.0005, 0.0003), parallelism);
    f.evaluate();
    auto before = f.touching();
    ASSERT_EQ(before.size(), 1u);
    f.set_xi(before[0].slot, Vec3{2e-7, -1e-7, 0});
    // Lift the corner by 0.6 margin (> margin / 2: a relisting) from core
    // distance 2 r - delta to 2 r + 0.6 margin - delta: apart, but listed.
    f.move_grain(1, {0, 0, 0.6 * kMargin});
    f.evaluate();
    EXPECT_EQ(f.contacts->work().feature_listings, 2);
    EXPECT_TRUE(f.touching().empty());
    // The relisting moved the entries to new slots, and the contact ended:
    // no spring record is held.
    const FeaturePairList& fp = f.contacts->feature_pairs();
    ASSERT_GT(fp.count, 0);
    auto records = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), fp.springs.id);
    for (std::size_t k = 0; k < records.extent(0); ++k)
      for (std::size_t r = 0; r < records.extent(1); ++r) EXPECT_EQ(records(k, r), kFreeRecord);
  }
}

// The grain pair's clearance must count the entries that the team scan left
// off the exact list (ExactEvaluations::rest_clearance). A cube hangs over a
// wide base, tilted so that its corners on one side (A) have a core gap of
// 0.2 margin and those on the other (B) 0.26 margin. It turns to lift A and
// lower B, and sinks. A's clearance runs out first; re-evaluated, A is
// farther, and its renewed clearance (~0.445 margin of path) outlasts the
// path at which B touches (~0.387 margin), all before any relisting. So a
// pair clearance taken from the evaluated entries alone (A's) would skip the
// grain pair through B's first contact steps. Each parallelism, skipping,
// must touch at every step exactly where a run that skips nothing does.
TEST(FeatureHistory, PairSkipWaitsForTheEntriesOffTheExactList) {
  const double gap_a = 0.2 * kMargin, gap_b = 0.26 * kMargin;
  const double base_edge = 0.03, lift = 1e-7;  // B's corners sink by `lift` a step from the turn
  auto scene = [&] {
    SceneDescription sc = open_scene();
    sc.materials = {make_material(1e4, 0.5e4, 1, 0.5)};
    sc.skin = kMargin;
    add_cube(sc, base_edge, kR, {0, 0, 0});
    // Tilted about x: the y = +h corners (A) lower than the y = -h ones (B).
    const double tilt = std::asin((gap_b - gap_a) / (2 * kHalf));
    const int cube = add_cube(sc, kEdge, kR, {0, 0, 0.03},
                              Eigen::Quaterniond(Eigen::AngleAxisd(-tilt, Eigen::Vector3d::UnitX())));
    double low = 1e300;
    for (const auto& v : world_vertices(sc, cube)) low = std::min(low, v.z());
    translate(sc, cube, Eigen::Vector3d(0, 0, base_edge / 2 - kR + 2 * kR + gap_a - low));
    return sc;
  }();
  const double turn = lift / kHalf;  // rad a step: A rises and B sinks by `lift`
  const Quat step_turn{std::cos(turn / 2), std::sin(turn / 2), 0, 0};
  const Vec3 sink{0, 0, -0.5 * lift};
  const int steps = 220;  // path ~2.23 lift a step: ~4.9e-5 < margin / 2, no relisting

  // Slots of the touching entries at each step.
  auto run = [&](GrainPairParallelism parallelism, bool skip) {
    Fixture f(scene, parallelism, skip);
    std::vector<std::vector<int>> touching;
    for (int n = 0; n < steps; ++n) {
      f.evaluate();
      std::vector<int> slots;
      for (const auto& t : f.touching()) slots.push_back(t.slot);
      touching.push_back(slots);
      f.move_grain(1, sink, step_turn);
    }
    EXPECT_EQ(f.contacts->work().feature_listings, 1) << "the scenario must stay within one listing";
    return touching;
  };
  const auto reference = run(GrainPairParallelism::ThreadPerPair, false);
  // The scenario: nothing touches at first, B's two corners touch at the end.
  ASSERT_TRUE(reference.front().empty());
  ASSERT_EQ(reference.back().size(), 2u);
  int first_contact = 0;
  while (first_contact < steps && reference[first_contact].empty()) ++first_contact;
  EXPECT_GT(first_contact, steps / 2);
  EXPECT_LT(first_contact, steps - 10);
  for (const GrainPairParallelism parallelism :
       {GrainPairParallelism::ThreadPerPair, GrainPairParallelism::TeamPerPair}) {
    SCOPED_TRACE(parallelism == GrainPairParallelism::TeamPerPair ? "team per grain pair" : "thread per grain pair");
    const auto skipping = run(parallelism, true);
    for (int n = 0; n < steps; ++n) EXPECT_EQ(skipping[n], reference[n]) << "step " << n;
  }
}

TEST(FeatureHistory, KeptAcrossACandidatePairRebuild) {
  Fixture f(corner_on_face(0.0005, 0.0003));
  f.evaluate();
  auto before = f.touching();
  ASSERT_EQ(before.size(), 1u);
  const Vec3 xi{-3e-7, 1e-7, 0};
  f.set_xi(before[0].slot, xi);
  const PairList rebuilt = candidate_pairs(f.s, f.scene);
  ASSERT_TRUE(f.contacts->on_rebuild(f.list, rebuilt).ok);
  f.list = rebuilt;
  f.evaluate();
  auto after = f.touching();
  ASSERT_EQ(after.size(), 1u);
  expect_vec_eq(after[0].xi, xi, 1e-20);
}

TEST(FeatureHistory, AListThatIsTooSmallGrowsToWhatTheListingNeeds) {
  // Two cubes face to face list many feature pairs (corners on faces, edges
  // on edges).
  SceneDescription scene = open_scene();
  scene.materials = {make_material(1e4, 5e3, 1, 0.5)};
  scene.skin = kMargin;
  add_cube(scene, kEdge, kR, {0, 0, 0});
  add_cube(scene, kEdge, kR, {0, 0, kEdge - kDelta});
  const FeaturePairCensus census = census_feature_pairs(scene, make_grain_state(scene));
  ASSERT_GT(census.listed, 2);
  SimulationSettings settings;
  settings.time_step = 1e-7;
  settings.feature_pairs_per_grain = 1;  // 2 slots a list for 2 grains
  auto engine = make_step_engine(scene, settings).engine;
  const ContactWork w = engine->contact_work();
  EXPECT_EQ(w.listed_feature_pairs, census.listed);
  EXPECT_EQ(w.feature_pair_growths, 1);  // the list filled at set-up; the other still has its 2 slots
  EXPECT_EQ(w.feature_pair_slots, 2 + census.listed + census.listed / 4);
}

}  // namespace
}  // namespace talus::test
