// Broad phase and bookkeeping: stable counting sort, coverage errors, the
// pair list against brute force, history carried across rebuilds, capacity
// overflow, material combination, the time step rules.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <set>
#include <utility>

#include "core/sphere_bed.hpp"
#include "kernels/contact_history.hpp"
#include "tests/physics/impact_helpers.hpp"

namespace talus::test {
namespace {

struct Cloud {
  DeviceView<Vec3*> position;
  DeviceView<Real*> radius;
  std::vector<Vec3> host_position;
  std::vector<Real> host_radius;
};

Cloud random_cloud(int n, double box, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, box), ur(0.5e-3, 1e-3);
  Cloud c{DeviceView<Vec3*>("p", n), DeviceView<Real*>("r", n), {}, {}};
  auto hp = Kokkos::create_mirror_view(c.position);
  auto hr = Kokkos::create_mirror_view(c.radius);
  for (int i = 0; i < n; ++i) {
    hp(i) = {u(rng), u(rng), u(rng)};
    hr(i) = ur(rng);
    c.host_position.push_back(hp(i));
    c.host_radius.push_back(hr(i));
  }
  Kokkos::deep_copy(c.position, hp);
  Kokkos::deep_copy(c.radius, hr);
  return c;
}

TEST(Binning, StableCountingSortAndCoverage) {
  const int n = 3000;
  Cloud c = random_cloud(n, 0.02, 7);
  CellBins bins(make_grid_spec({0, 0, 0}, {0.02, 0.02, 0.02}, 2.2e-3), n);
  ASSERT_EQ(bin_grains(c.position, bins), -1);
  auto start = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), bins.cell_start);
  auto sorted = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), bins.sorted_grain);
  auto cell = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), bins.grain_cell);
  const int ncell = bins.grid.cell_count();
  EXPECT_EQ(start(ncell), n);
  std::vector<int> seen(n, 0);
  for (int cidx = 0; cidx < ncell; ++cidx)
    for (int k = start(cidx); k < start(cidx + 1); ++k) {
      EXPECT_EQ(cell(sorted(k)), cidx);
      if (k > start(cidx)) {
        EXPECT_LT(sorted(k - 1), sorted(k));  // stable: index order inside a cell
      }
      ++seen[sorted(k)];
    }
  for (int i = 0; i < n; ++i) EXPECT_EQ(seen[i], 1);
  // A grain outside the grid is reported, lowest index first.
  auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.position);
  hp(1234) = {0.5, 0, 0};
  hp(2000) = {-1, 0, 0};
  Kokkos::deep_copy(c.position, hp);
  EXPECT_EQ(bin_grains(c.position, bins), 1234);
}

TEST(PairList, MatchesBruteForceSortedRowsAndSecondIndex) {
  const int n = 2000;
  const double skin = 2e-4;
  Cloud c = random_cloud(n, 0.02, 11);
  CellBins bins(make_grid_spec({0, 0, 0}, {0.02, 0.02, 0.02}, 2e-3 + skin), n);
  ASSERT_EQ(bin_grains(c.position, bins), -1);
  PairList list(n, 20 * n);
  const int count = build_pair_list(bins, c.position, c.radius, skin, list);
  std::set<std::pair<int, int>> expected;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const Real cut = c.host_radius[i] + c.host_radius[j] + skin;
      if (norm2(c.host_position[j] - c.host_position[i]) < cut * cut) expected.insert({i, j});
    }
  ASSERT_EQ(count, static_cast<int>(expected.size()));
  ASSERT_GT(count, n);  // dense enough to exercise rows
  auto off = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list.row_offset);
  auto first = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list.first);
  auto second = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list.second);
  auto soff = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list.as_second_offset);
  auto spair = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), list.as_second_pair);
  std::set<std::pair<int, int>> found;
  for (int i = 0; i < n; ++i)
    for (int k = off(i); k < off(i + 1); ++k) {
      EXPECT_EQ(first(k), i);
      if (k > off(i)) {
        EXPECT_LT(second(k - 1), second(k));
      }
      found.insert({i, second(k)});
    }
  EXPECT_EQ(found, expected);
  int listed = 0;
  for (int j = 0; j < n; ++j)
    for (int m = soff(j); m < soff(j + 1); ++m) {
      EXPECT_EQ(second(spair(m)), j);
      if (m > soff(j)) {
        EXPECT_LT(spair(m - 1), spair(m));
      }
      ++listed;
    }
  EXPECT_EQ(listed, count);
  // Too small a buffer: the count is returned, nothing is filled.
  PairList small(n, count - 1);
  EXPECT_EQ(build_pair_list(bins, c.position, c.radius, skin, small), count);
  EXPECT_EQ(small.pair_count, 0);
}

TEST(ContactHistory, CarriedByPairAcrossRebuildAndOverflowReported) {
  const int n = 1500;
  const double skin = 2e-4;
  Cloud c = random_cloud(n, 0.015, 3);
  CellBins bins(make_grid_spec({0, 0, 0}, {0.015, 0.015, 0.015}, 2e-3 + skin), n);
  ASSERT_EQ(bin_grains(c.position, bins), -1);
  PairList before(n, 20 * n), after(n, 20 * n);
  build_pair_list(bins, c.position, c.radius, skin, before);
  ContactHistory h_before(20 * n), h_after(20 * n);
  // Tag each pair's history with its grains.
  {
    auto xi = Kokkos::create_mirror_view(h_before.tangential_displacement);
    auto f = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), before.first);
    auto s = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), before.second);
    for (int k = 0; k < before.pair_count; ++k) xi(k) = {double(f(k)), double(s(k)), 1};
    Kokkos::deep_copy(h_before.tangential_displacement, xi);
  }
  // Move grains (shuffles rows and cells), rebuild, carry.
  auto hp = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), c.position);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> du(-3e-4, 3e-4);
  for (int i = 0; i < n; ++i) {
    hp(i).x = std::min(std::max(hp(i).x + du(rng), 0.0), 0.015);
    hp(i).y = std::min(std::max(hp(i).y + du(rng), 0.0), 0.015);
  }
  Kokkos::deep_copy(c.position, hp);
  ASSERT_EQ(bin_grains(c.position, bins), -1);
  build_pair_list(bins, c.position, c.radius, skin, after);
  ASSERT_TRUE(carry_history(before, h_before, after, h_after).ok);
  auto f0 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), before.first);
  auto s0 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), before.second);
  std::set<std::pair<int, int>> old_pairs;
  for (int k = 0; k < before.pair_count; ++k) old_pairs.insert({f0(k), s0(k)});
  auto f1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), after.first);
  auto s1 = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), after.second);
  auto xi = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), h_after.tangential_displacement);
  int carried = 0, fresh = 0;
  for (int k = 0; k < after.pair_count; ++k) {
    if (old_pairs.count({f1(k), s1(k)})) {
      EXPECT_EQ(xi(k).x, f1(k));
      EXPECT_EQ(xi(k).y, s1(k));
      ++carried;
    } else {
      EXPECT_EQ(norm2(xi(k)), 0.0);
      ++fresh;
    }
  }
  EXPECT_GT(carried, 100);
  EXPECT_GT(fresh, 0);
  ContactHistory tiny(after.pair_count - 1);
  const HistoryStatus st = carry_history(before, h_before, after, tiny);
  EXPECT_FALSE(st.ok);
  EXPECT_EQ(st.needed, after.pair_count);
  EXPECT_NE(st.message().find(std::to_string(after.pair_count)), std::string::npos);
}

// A rebuild that finds more candidate pairs than the list holds grows the
// lists and the per-pair buffers instead of stopping the run, the current
// list's springs kept. A poured bed with friction starts with the slots its
// first list needs; as it settles its pairs outgrow them at a later rebuild,
// and the run is bitwise the one that had room from the start.
TEST(Simulation, ACandidatePairListThatOutgrowsItsBufferGrowsItAndChangesNoBit) {
  SphereBedSpec spec;
  spec.grain_count = 500;
  spec.grains_across = 8;
  spec.spacing = 1.3;  // apart at the start: the pairs come as the bed packs
  spec.jitter = 0.004;
  spec.grain_material = make_material(1e3, 5e2, 0.5, 0.4);
  spec.wall_material = spec.grain_material;
  const SceneDescription bed = make_poured_sphere_bed(spec);
  const int first_pairs = Simulation(bed).candidate_pairs();
  const int grains = static_cast<int>(bed.grains.size());
  auto run = [&](int pairs_per_grain, long& growths_at_start, long& growths, int& capacity) {
    SimulationSettings settings;
    settings.pairs_per_grain = pairs_per_grain;
    Simulation sim(bed, settings);
    growths_at_start = sim.step_engine().pair_growths();
    sim.run_steps(30000);
    growths = sim.step_engine().pair_growths();
    capacity = sim.step_engine().pair_capacity();
    auto p = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.step_engine().state().position);
    auto v = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), sim.step_engine().state().velocity);
    std::vector<double> out;
    for (int i = 0; i < grains; ++i) out.insert(out.end(), {p(i).x, p(i).y, p(i).z, v(i).x, v(i).y, v(i).z});
    return out;
  };
  long small_start = 0, small_growths = 0, roomy_start = 0, roomy_growths = 0;
  int small_capacity = 0, roomy_capacity = 0;
  const int fitting = std::max(1, (first_pairs + grains - 1) / grains);
  const std::vector<double> small = run(fitting, small_start, small_growths, small_capacity);
  const std::vector<double> roomy = run(32, roomy_start, roomy_growths, roomy_capacity);
  ASSERT_EQ(small.size(), roomy.size());
  EXPECT_EQ(std::memcmp(small.data(), roomy.data(), small.size() * sizeof(double)), 0);
  EXPECT_EQ(small_start, 0);
  EXPECT_GE(small_growths, 1) << "the bed's candidate pairs never outgrew the " << fitting << " slots a grain";
  EXPECT_GT(small_capacity, fitting * grains);
  EXPECT_EQ(roomy_growths, 0);
  EXPECT_EQ(roomy_capacity, 32 * grains);
}

TEST(Simulation, GrainLeavingTheDomainIsAnError) {
  SceneDescription scene = open_scene();
  scene.materials = {make_material(kStiffness, 0, 1, 0)};
  add_sphere(scene, {0.019, 0, 0}, kRadius, kDensity, 0, {5, 0, 0});
  Simulation sim(scene);
  try {
    sim.run_for(1e-3);
    FAIL() << "expected the grain to leave the domain";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("grain 0"), std::string::npos) << e.what();
  }
}

TEST(Simulation, TimeStepAutomaticAndRefusedAboveStability) {
  SceneDescription scene = open_scene();
  const double e = 0.5;
  scene.materials = {make_material(kStiffness, 0, e, 0)};
  add_sphere(scene, {0, 0, 0}, kRadius, kDensity, 0);
  Simulation automatic(scene);
  const double m = scene.grains[0].mass;
  EXPECT_DOUBLE_EQ(automatic.time_step(), 0.05 * std::sqrt(m / kStiffness));
  // Limit of the pair: k = Kn/2, m_red = m/2, zeta of e.
  const double zeta = damping_ratio_from_restitution(e);
  const double limit = 2 * (std::sqrt(1 + zeta * zeta) - zeta) / std::sqrt(kStiffness / m);
  EXPECT_NEAR(automatic.stability_limit(), limit, 1e-12 * limit);
  SimulationSettings settings;
  settings.time_step = 1.01 * limit;
  try {
    Simulation refused(scene, settings);
    FAIL() << "expected the time step to be refused";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("stability limit"), std::string::npos) << ex.what();
  }
  settings.time_step = 0.99 * limit;
  EXPECT_NO_THROW(Simulation accepted(scene, settings));
}

TEST(Materials, CombinedAsReferenceValues) {
  const Material a = make_material(1e5, 4e4, 0.5, 0.3), b = make_material(3e5, 2e4, 0.2, 0.6);
  const PairLaw ab = combine_grain_grain(a, b);
  EXPECT_DOUBLE_EQ(ab.normal_stiffness, 1e5 * 3e5 / 4e5);
  EXPECT_DOUBLE_EQ(ab.tangential_stiffness, 4e4 * 2e4 / 6e4);
  EXPECT_DOUBLE_EQ(ab.friction, 0.6);
  const Material wall = make_material(1e5, 1e5, 0.9, 0.1);
  EXPECT_DOUBLE_EQ(combine_wall_grain(wall, b).friction, 0.1);
  // c = 2 sqrt(Kn m) |ln e| / sqrt(pi^2 + ln^2 e)
  const PairLaw aa = combine_grain_grain(a, a);
  const double m_red = 1e-5;
  EXPECT_NEAR(damping_coefficient(aa, m_red),
              2 * std::sqrt(aa.normal_stiffness * m_red) * std::fabs(std::log(0.5)) /
                  std::sqrt(kPi * kPi + std::log(0.5) * std::log(0.5)),
              1e-15);
  EXPECT_THROW(damping_ratio_from_restitution(0), std::invalid_argument);
  EXPECT_THROW(damping_ratio_from_restitution(1.2), std::invalid_argument);
}

}  // namespace
}  // namespace talus::test
