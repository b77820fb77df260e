// A small Voronoi column (each grain its own sphero-polyhedral shape)
// released on the base: it collapses and comes to rest, with no grain
// through the base and small overlaps; and the same run twice is bitwise the
// same (fixed-order reductions, no floating-point atomics).
//
// Size and stiffness are reduced for CI (a few seconds on 2 cores): a
// 1 cm x 1 cm x 1.2 cm column of d = 2 mm cells (about 120 grains, r = 0.1 d,
// 20 % removed) with Kn = 1e3 rho g d^2 (1e6 in the paper-equivalent set,
// docs/contact_model.md) and dt = 0.035 sqrt(m_mean / Kn) (the paper-equivalent factor;
// 0.1 leaves a kinetic energy floor of about 5e-6 of the peak: the several
// vertex contacts of one face-to-face contact stiffen it beyond Kn).
#include "tests/polyhedra/voronoi_column.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>

namespace talus::test {
namespace {

constexpr double kD = kColumnCell;

using Pile = Column;

Pile make_pile(std::uint64_t seed) {
  Pile p = make_column(seed);
  double m_mean = 0, m_min = p.scene.grains.front().mass;
  for (const auto& g : p.scene.grains) {
    m_mean += g.mass;
    m_min = std::min(m_min, g.mass);
  }
  m_mean /= static_cast<double>(p.scene.grains.size());
  std::printf("pile: %zu grains, m_min / m_mean = %.3f\n", p.scene.grains.size(), m_min / m_mean);
  return p;
}

// Lowest core vertex over all grains (z of the base is 0).
double lowest_core_point(const SceneDescription& scene, const HostState& h) {
  double low = INFINITY;
  for (std::size_t i = 0; i < scene.grains.size(); ++i)
    for (const auto& v : scene.shapes[scene.grains[i].shape_id].vertices)
      low = std::min(low, (h.position[i] + h.orientation[i] * v).z());
  return low;
}

TEST(VoronoiPile, ComesToRestOnTheBase) {
  Pile p = make_pile(3);
  const int n = static_cast<int>(p.scene.grains.size());
  ASSERT_GT(n, 80);
  auto engine = make_step_engine(p.scene, p.settings).engine;
  const long check = 250, max_steps = 40000;
  double peak = 0, kinetic = 0, max_overlap = 0;
  long steps = 0;
  bool rest = false;
  while (steps < max_steps) {
    engine->advance(check);
    steps += check;
    const EnergyReport r = engine->energy();
    kinetic = r.kinetic();
    peak = std::max(peak, kinetic);
    max_overlap = std::max(max_overlap, r.max_overlap);
    if (steps % 2500 == 0 || r.max_overlap > 0.05 * kD)
      std::printf("t = %.4f s  kinetic %.3e J (%.2e of peak)  max speed %.2e m/s  max overlap %.2e d  pair contacts %d  "
                  "walls %d\n",
                  steps * p.settings.time_step, kinetic, kinetic / peak, r.max_speed, r.max_overlap / kD,
                  r.pair_contacts, r.wall_contacts);
    if (peak > 0 && kinetic < 1e-8 * peak) {
      rest = true;
      break;
    }
  }
  std::printf("%d grains: kinetic %.3e J = %.2e of the peak %.3e J after %ld steps (%.3f s); max overlap %.3e d\n", n,
              kinetic, kinetic / peak, peak, steps, steps * p.settings.time_step, max_overlap / kD);
  EXPECT_TRUE(rest) << "kinetic energy " << kinetic / peak << " of its peak after " << steps << " steps";
  EXPECT_LT(max_overlap, 0.05 * kD);
  const HostState h = host_state(*engine);
  // No core below the base: the dilated grain reaches at most r below a core
  // vertex, and the overlap with the base is < 5 % of d.
  EXPECT_GT(lowest_core_point(p.scene, h), p.scene.shapes[0].sphero_radius - 0.05 * kD);
  EXPECT_GT(engine->rebuild_count(), 0);
}

// Every grain's position, velocity, torque and orientation, bit for bit.
void expect_bitwise_equal(const HostState& a, const HostState& b) {
  ASSERT_EQ(a.position.size(), b.position.size());
  for (std::size_t i = 0; i < a.position.size(); ++i) {
    EXPECT_EQ(std::memcmp(a.position[i].data(), b.position[i].data(), sizeof(double) * 3), 0) << "grain " << i;
    EXPECT_EQ(std::memcmp(a.velocity[i].data(), b.velocity[i].data(), sizeof(double) * 3), 0) << "grain " << i;
    EXPECT_EQ(std::memcmp(a.torque[i].data(), b.torque[i].data(), sizeof(double) * 3), 0) << "grain " << i;
    EXPECT_EQ(std::memcmp(a.orientation[i].coeffs().data(), b.orientation[i].coeffs().data(), sizeof(double) * 4), 0)
        << "grain " << i;
  }
}

TEST(VoronoiPile, TwoRunsAreBitwiseIdentical) {
  auto run = [] {
    Pile p = make_pile(5);
    auto engine = make_step_engine(p.scene, p.settings).engine;
    engine->advance(800);
    return host_state(*engine);
  };
  const HostState a = run(), b = run();
  expect_bitwise_equal(a, b);
  // And the run did something: grains moved.
  Pile p = make_pile(5);
  double moved = 0;
  for (std::size_t i = 0; i < a.position.size(); ++i) {
    const auto& x0 = p.scene.grains[i].position;
    moved = std::max(moved, (a.position[i] - Eigen::Vector3d(x0[0], x0[1], x0[2])).norm());
  }
  EXPECT_GT(moved, 1e-4);
}

// The pile of seed 7 after 1500 steps (it collapses, relists and ends
// contacts), with its settings changed by `configure`.
template <class Configure>
HostState collapse_pile(const Configure& configure) {
  Pile p = make_pile(7);
  configure(p.settings);
  auto engine = make_step_engine(p.scene, p.settings).engine;
  engine->advance(1500);
  return host_state(*engine);
}

// The geometry pass skips feature pairs whose clearance proves them apart
// (docs/polyhedral_step.md); the skip only omits work, so the run with it is
// bitwise the run that evaluates every listed feature pair exactly. 1500
// steps: the column collapses, relists and ends contacts.
TEST(VoronoiPile, SkippingFarFeaturePairsChangesNoBit) {
  const HostState a = collapse_pile([](SimulationSettings& s) { s.skip_by_clearance = true; });
  const HostState b = collapse_pile([](SimulationSettings& s) { s.skip_by_clearance = false; });
  expect_bitwise_equal(a, b);
}

// The GPU's parallelism, a team per grain pair: the listing's units spread
// over the lanes and placed by a scan, the exact evaluations compacted onto
// a list, and the evaluation walking only a grain pair's entries on it, in
// list order (docs/polyhedral_step.md). Its lists and sums are in the
// thread-per-pair order, so 1500 steps of the collapsing pile, with
// relistings, starting and ending contacts, must be bitwise the
// thread-per-pair run, on every backend.
TEST(VoronoiPile, TeamPerGrainPairIsTheThreadPerPairRun) {
  const HostState a =
      collapse_pile([](SimulationSettings& s) { s.parallelism = GrainPairParallelism::ThreadPerPair; });
  const HostState b =
      collapse_pile([](SimulationSettings& s) { s.parallelism = GrainPairParallelism::TeamPerPair; });
  expect_bitwise_equal(a, b);
}

// A listing that needs more feature pair slots than a list holds grows the
// list (by a quarter more than it needs) instead of stopping the run; room
// never enters the arithmetic, so 400 steps (relistings included) that start
// with 10 slots per grain and grow are bitwise those that had 1000 from the
// start, in both parallelisms (the team form's scratch grows too).
// 400 steps of the pile in one parallelism with its settings changed by
// `configure`: the state and the contact work at the end.
struct PileOutcome {
  HostState state;
  ContactWork work;
};
template <class Configure>
PileOutcome advance_pile(GrainPairParallelism form, const Configure& configure) {
  Pile p = make_pile(7);
  p.settings.parallelism = form;
  configure(p.settings);
  auto engine = make_step_engine(p.scene, p.settings).engine;
  engine->advance(400);
  return PileOutcome{host_state(*engine), engine->contact_work()};
}

TEST(VoronoiPile, AListingThatOutgrowsItsBufferGrowsItAndChangesNoBit) {
  auto run = [](GrainPairParallelism form, int slots_per_grain) {
    return advance_pile(form, [&](SimulationSettings& s) { s.feature_pairs_per_grain = slots_per_grain; });
  };
  for (const GrainPairParallelism form : {GrainPairParallelism::ThreadPerPair, GrainPairParallelism::TeamPerPair}) {
    const PileOutcome small = run(form, 10), roomy = run(form, 1000);
    expect_bitwise_equal(small.state, roomy.state);
    const long grains = static_cast<long>(small.state.position.size());
    EXPECT_GT(small.work.listed_feature_pairs, 10 * grains);  // 10 slots a grain were too few
    EXPECT_GE(small.work.feature_pair_growths, 2);           // each of the two alternating lists grew
    EXPECT_GE(small.work.feature_pair_slots, small.work.listed_feature_pairs);
    EXPECT_EQ(roomy.work.feature_pair_growths, 0);
    EXPECT_EQ(roomy.work.feature_pair_slots, 2 * 1000 * grains);
  }
}

// A grain pair whose touching feature pairs outnumber its spring records is
// deferred, the records of every grain pair grown and the pair evaluated
// alone: with one record a grain pair to start, the pile (in both
// parallelisms) grows its blocks and is bitwise the run that had 32.
TEST(VoronoiPile, SpringRecordsThatRunOutGrowAndChangeNoBit) {
  auto run = [](GrainPairParallelism form, int springs) {
    return advance_pile(form, [&](SimulationSettings& s) { s.springs_per_pair = springs; });
  };
  for (const GrainPairParallelism form : {GrainPairParallelism::ThreadPerPair, GrainPairParallelism::TeamPerPair}) {
    const PileOutcome small = run(form, 1), roomy = run(form, 32);
    expect_bitwise_equal(small.state, roomy.state);
    EXPECT_GE(small.work.spring_growths, 1);
    EXPECT_GT(small.work.spring_records_per_pair, 1);
    EXPECT_EQ(roomy.work.spring_growths, 0);
    EXPECT_EQ(roomy.work.spring_records_per_pair, 32);
  }
}

// A rebuild that finds more candidate grain pairs than the lists hold grows
// them and every per-pair buffer (by a quarter more than it needs) instead of
// stopping the run, with the current list, its feature pairs and history
// kept. The pile's grains, moved apart by a quarter of their spacing, fall
// onto each other with just the slots their first list needs, so the growth
// comes at a later rebuild, with contacts and springs to carry; the run is
// bitwise the one that had room from the start, in both parallelisms.
TEST(VoronoiPile, ACandidatePairListThatOutgrowsItsBufferGrowsItAndChangesNoBit) {
  struct Outcome {
    HostState state;
    int capacity;
    long growths_at_start, growths;
  };
  auto poured = []() {
    Pile p = make_pile(7);
    for (auto& g : p.scene.grains)
      for (double& x : g.position) x *= 1.25;  // about the base's centre (0, 0, 0)
    return p;
  };
  auto run = [&](GrainPairParallelism form, int pairs_per_grain) {
    Pile p = poured();
    p.settings.parallelism = form;
    p.settings.pairs_per_grain = pairs_per_grain;
    auto engine = make_step_engine(p.scene, p.settings).engine;
    const long at_start = engine->pair_growths();
    engine->advance(1500);
    return Outcome{host_state(*engine), engine->pair_capacity(), at_start, engine->pair_growths()};
  };
  Pile p = poured();
  const int grains = static_cast<int>(p.scene.grains.size());
  const int first_pairs = make_step_engine(p.scene, p.settings).engine->pair_count();
  const int fitting = std::max(1, (first_pairs + grains - 1) / grains);  // slots a grain the first list fits in
  for (const GrainPairParallelism form : {GrainPairParallelism::ThreadPerPair, GrainPairParallelism::TeamPerPair}) {
    const Outcome small = run(form, fitting), roomy = run(form, 64);
    expect_bitwise_equal(small.state, roomy.state);
    EXPECT_EQ(small.growths_at_start, 0);
    EXPECT_GE(small.growths, 1) << "the pile's candidate pairs never outgrew the " << fitting << " slots a grain";
    EXPECT_GT(small.capacity, fitting * grains);
    EXPECT_EQ(roomy.growths, 0);
    EXPECT_EQ(roomy.capacity, 64 * grains);
  }
}

}  // namespace
}  // namespace talus::test
