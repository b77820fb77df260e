// Voronoi prism packings: tiling, counts, solid fraction, reproducibility,
// grain validity and placement.
#include <kernels/constants.hpp>
#include "core/voronoi_packing.hpp"

#include "core/erosion.hpp"
#include "core/packing_report.hpp"

#include "point_distance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#ifdef _OPENMP
#include <omp.h>
#endif

using talus::core::CrossSection;
using talus::core::PackingParams;

namespace {

PackingParams small_square() {
  PackingParams p;
  p.section = CrossSection::square(0.02);  // 2 cm: 10 cells across
  p.height = 0.04;                         // 4 cm
  p.cell_size = 0.002;
  p.seed = 42;
  return p;
}

template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

}  // namespace

TEST(VoronoiPacking, RawCellsTileThePrism) {
  const std::vector<CrossSection> sections = {CrossSection::square(0.01), CrossSection::triangle(0.012),
                                              CrossSection::rectangle(0.012, 0.006), CrossSection::circle(0.006, 24),
                                              CrossSection::polygon({{0, 0}, {0.01, 0.001}, {0.006, 0.008}})};
  for (const auto& section : sections) {
    PackingParams p;
    p.section = section;
    p.height = 0.01;
    p.cell_size = 0.002;
    const talus::core::Tessellation t = talus::core::tessellate_prism(p);
    EXPECT_TRUE(t.invalid.empty()) << section.describe() << ": " << (t.invalid.empty() ? "" : t.invalid[0].second);
    double voro_sum = 0.0, shape_sum = 0.0;
    for (const auto& c : t.cells) {
      voro_sum += c.volume;
      shape_sum += talus::core::compute_mass_properties(c.cell).volume;
      // Every cell vertex lies in the prism.
      for (const auto& v : c.cell.vertices) {
        for (int k = 0; k < static_cast<int>(section.vertices().size()); ++k)
          EXPECT_LE(section.edge_normal(k).dot(v.head<2>()), section.edge_offset(k) + 1e-15);
        EXPECT_GE(v.z(), -1e-15);
        EXPECT_LE(v.z(), p.height + 1e-15);
      }
    }
    EXPECT_NEAR(voro_sum, t.prism_volume, 1e-9 * t.prism_volume) << section.describe();
    EXPECT_NEAR(shape_sum, t.prism_volume, 1e-9 * t.prism_volume) << section.describe();
    EXPECT_EQ(t.cells.size(), t.seeds.size());
  }
}

TEST(VoronoiPacking, SmallSquareColumnCountAndSolidFraction) {
  PackingParams p = small_square();
  const double expected_cells = p.section.area() * p.height / std::pow(p.cell_size, 3);  // 2000
  const talus::core::Packing full = [&] {
    PackingParams q = p;
    q.removal_fraction = 0.0;
    return talus::core::generate_voronoi_packing(q);
  }();
  const talus::core::Packing kept = talus::core::generate_voronoi_packing(p);
  // The lattice puts one seed per interior cube: the count is exact here
  // (prism = whole number of cubes).
  EXPECT_EQ(kept.cell_count, static_cast<int>(std::lround(expected_cells)));
  EXPECT_NEAR(kept.cell_volume_sum, kept.prism_volume, 1e-9 * kept.prism_volume);
  const int valid = kept.cell_count - static_cast<int>(kept.rejected.size());
  EXPECT_EQ(kept.removed_count, static_cast<int>(std::lround(0.2 * valid)));
  EXPECT_EQ(static_cast<int>(kept.grains.size()) + kept.removed_count + static_cast<int>(kept.rejected.size()),
            kept.cell_count);
  EXPECT_LT(kept.rejected.size(), 0.01 * kept.cell_count);

  const auto r_full = talus::core::make_packing_report(full);
  const auto r_kept = talus::core::make_packing_report(kept);
  // Rounding the cells (r = 0.1 d) loses a few percent of the prism; removal
  // then keeps 80 % of the grains, so about 80 % of that solid fraction.
  EXPECT_GT(r_full.solid_fraction, 0.90);
  EXPECT_LT(r_full.solid_fraction, 1.0);
  EXPECT_NEAR(r_kept.solid_fraction / r_full.solid_fraction, 0.8, 0.01);
  EXPECT_NEAR(r_kept.equivalent_diameter_mean, std::cbrt(6.0 / talus::kPi * r_full.solid_fraction) * p.cell_size,
              0.05 * p.cell_size);
  std::printf("solid fraction before removal %.4f\n%s", r_full.solid_fraction,
              talus::core::format_packing_report(r_kept).c_str());
}

TEST(VoronoiPacking, PaperSquareAtOneCentimetreHeight) {
  // The paper's 5 cm square, d = 0.2 cm, at its smallest height H = 1 cm:
  // 25 x 25 x 5 = 3125 cells, 80 % kept. (H = 10 cm, 25 000 grains, is
  // measured by bench/talus_packing_figures, recorded in bench/README.md.)
  PackingParams p;
  p.height = 0.01;
  const auto packing = talus::core::generate_voronoi_packing(p);
  EXPECT_EQ(packing.cell_count, 3125);
  EXPECT_LE(packing.rejected.size(), 5u);
  EXPECT_NEAR(static_cast<double>(packing.grains.size()), 2500.0, 1.0);
  const auto report = talus::core::make_packing_report(packing);
  EXPECT_NEAR(report.solid_fraction, 0.8 * 0.98, 0.01);
  EXPECT_GT(report.shortest_edge, 0.0);
}

template <class Packing>
void expect_same_packing(const Packing& a, const Packing& b) {
  ASSERT_EQ(a.grains.size(), b.grains.size());
  ASSERT_EQ(a.rejected.size(), b.rejected.size());
  for (std::size_t i = 0; i < a.grains.size(); ++i) {
    const auto& ga = a.grains[i];
    const auto& gb = b.grains[i];
    ASSERT_EQ(ga.cell_id, gb.cell_id);
    ASSERT_TRUE(same_bits(ga.position, gb.position));
    ASSERT_TRUE(same_bits(ga.orientation.coeffs(), gb.orientation.coeffs()));
    ASSERT_TRUE(same_bits(ga.mass.principal_moments, gb.mass.principal_moments));
    ASSERT_EQ(ga.shape.vertices.size(), gb.shape.vertices.size());
    for (std::size_t k = 0; k < ga.shape.vertices.size(); ++k)
      ASSERT_TRUE(same_bits(ga.shape.vertices[k], gb.shape.vertices[k]));
    ASSERT_EQ(ga.shape.edges, gb.shape.edges);
  }
}

TEST(VoronoiPacking, FixedSeedReproducesBitForBit) {
  PackingParams p = small_square();
  p.height = 0.02;
  const auto a = talus::core::generate_voronoi_packing(p);
  const auto b = talus::core::generate_voronoi_packing(p);
  expect_same_packing(a, b);
  // Another seed: another packing.
  p.seed += 1;
  const auto c = talus::core::generate_voronoi_packing(p);
  ASSERT_FALSE(c.grains.empty());
  EXPECT_FALSE(same_bits(c.grains[0].position, a.grains[0].position) && c.grains.size() == a.grains.size() &&
               c.grains[0].cell_id == a.grains[0].cell_id);
}

#ifdef _OPENMP
TEST(VoronoiPacking, ThreadCountDoesNotChangeThePacking) {
  PackingParams p = small_square();
  p.height = 0.02;
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const auto one = talus::core::generate_voronoi_packing(p);
  omp_set_num_threads(3);
  const auto three = talus::core::generate_voronoi_packing(p);
  omp_set_num_threads(threads);
  expect_same_packing(one, three);
}
#endif

TEST(VoronoiPacking, GrainsArePlacedInsideTheirCells) {
  PackingParams p;
  p.section = CrossSection::triangle(0.012);
  p.height = 0.01;
  p.removal_fraction = 0.0;
  const auto t = talus::core::tessellate_prism(p);
  const auto packing = talus::core::generate_voronoi_packing(p);
  const double r = p.sphero_ratio * p.cell_size;
  std::size_t next = 0;
  for (const auto& g : packing.grains) {
    while (t.cells[next].id != g.cell_id) ++next;
    const auto& cell = t.cells[next].cell;
    // World core vertices: inside every cell face moved in by r (the grain
    // stays in its cell), and on at least one of them (it keeps its size).
    double closest = INFINITY;
    for (const auto& v : g.shape.vertices) {
      const Eigen::Vector3d w = g.orientation * v + g.position;
      for (const auto& f : cell.faces) {
        const double gap = (f.offset - r) - f.normal.dot(w);
        EXPECT_GE(gap, -1e-15);
        closest = std::min(closest, gap);
      }
    }
    EXPECT_LT(closest, 1e-15);
    EXPECT_NEAR(g.orientation.norm(), 1.0, 1e-14);
    EXPECT_DOUBLE_EQ(g.shape.sphero_radius, r);
  }
}

TEST(VoronoiPacking, GrainMassPropertiesMatchMonteCarlo) {
  // Eroded Voronoi grains (body frame) against stratified Monte Carlo.
  PackingParams p;
  p.section = CrossSection::square(0.006);
  p.height = 0.006;
  p.removal_fraction = 0.0;
  const auto packing = talus::core::generate_voronoi_packing(p);
  ASSERT_GE(packing.grains.size(), 3u);
  std::mt19937_64 rng(99);
  for (std::size_t gi = 0; gi < 3; ++gi) {
    const auto& g = packing.grains[gi * packing.grains.size() / 3];
    const double r = g.shape.sphero_radius;
    Eigen::Vector3d lo = g.shape.vertices[0], hi = lo;
    for (const auto& v : g.shape.vertices) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    lo.array() -= r;
    hi.array() += r;
    const Eigen::Vector3d ext = hi - lo;
    const int n = 90;
    double hits = 0;
    Eigen::Vector3d first = Eigen::Vector3d::Zero();
    Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        for (int k = 0; k < n; ++k) {
          const Eigen::Vector3d u((rng() >> 11) * 0x1.0p-53, (rng() >> 11) * 0x1.0p-53, (rng() >> 11) * 0x1.0p-53);
          const Eigen::Vector3d x = lo + ext.cwiseProduct(Eigen::Vector3d(i, j, k) + u) / n;
          if (talus::core::testing::distance_to_core(g.shape, x) <= r) {
            hits += 1;
            first += x;
            second += x * x.transpose();
          }
        }
    const double w = ext.prod() / (double(n) * n * n);
    const double vol = hits * w;
    const Eigen::Vector3d centre = first / hits;
    const Eigen::Matrix3d cov = second * w - vol * centre * centre.transpose();
    const Eigen::Matrix3d inertia = cov.trace() * Eigen::Matrix3d::Identity() - cov;
    EXPECT_NEAR(vol, g.mass.volume, 0.005 * g.mass.volume);
    EXPECT_NEAR(centre.norm(), 0.0, 0.005 * std::cbrt(g.mass.volume));  // body frame: centre at origin
    EXPECT_NEAR((inertia - g.mass.inertia).norm(), 0.0, 0.005 * g.mass.inertia.norm());
    std::printf("grain %d: MC volume %.2e, inertia %.2e relative\n", g.cell_id, vol / g.mass.volume - 1,
                (inertia - g.mass.inertia).norm() / g.mass.inertia.norm());
  }
}

TEST(VoronoiPacking, SliversAndTinyClippedCellsAreValidOrCounted) {
  // A thin, acute polygon section clips many cells into slivers; a large r
  // (0.3 d) rejects the smallest.
  PackingParams p;
  p.section = CrossSection::polygon({{0, 0}, {0.02, 0.0}, {0.0005, 0.003}});
  p.height = 0.006;
  p.sphero_ratio = 0.3;
  p.removal_fraction = 0.0;
  const auto packing = talus::core::generate_voronoi_packing(p);
  EXPECT_GT(packing.rejected.size(), 0u);
  EXPECT_GT(packing.grains.size(), 0u);
  EXPECT_EQ(packing.grains.size() + packing.rejected.size(), static_cast<std::size_t>(packing.cell_count));
  for (const auto& rc : packing.rejected) EXPECT_FALSE(rc.reason.empty());
  for (const auto& g : packing.grains) {
    EXPECT_NO_THROW(talus::core::validate_shape(g.shape));
    EXPECT_TRUE(g.mass.inertia.allFinite());
    EXPECT_GT(g.mass.principal_moments.minCoeff(), 0.0);
    EXPECT_GT(g.mass.volume, 0.0);
  }
  std::printf("sliver section: %d cells, %zu rejected (first: %s), %zu grains\n", packing.cell_count,
              packing.rejected.size(), packing.rejected.empty() ? "-" : packing.rejected[0].reason.c_str(),
              packing.grains.size());
}

TEST(VoronoiPacking, BadParametersThrow) {
  PackingParams p = small_square();
  p.removal_fraction = 1.0;
  EXPECT_THROW(talus::core::generate_voronoi_packing(p), std::invalid_argument);
  p = small_square();
  p.cell_size = -1;
  EXPECT_THROW(talus::core::generate_voronoi_packing(p), std::invalid_argument);
  p = small_square();
  p.jitter = 0.0;
  EXPECT_THROW(talus::core::generate_voronoi_packing(p), std::invalid_argument);
}
