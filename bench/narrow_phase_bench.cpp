// Micro-benchmarks of the sphero-polyhedral narrow phase (Google Benchmark).
//
//   OMP_NUM_THREADS=2 OMP_PROC_BIND=false build/<dir>/bench/talus_narrow_phase_bench --benchmark_min_time=0.2
//
// Three levels, each on the code the step runs:
//  * FeatureDistance/*: the exact distance routines of
//    kernels/feature_distance.hpp, called on the host (they are
//    KOKKOS_INLINE_FUNCTIONs), one call per iteration on the next of 256
//    precomputed random configurations, so neither the branch predictor nor
//    the compiler sees one fixed input.
//  * GrainPair/*: the per-grain-pair work of the polyhedral step for two
//    rounded Voronoi grains in contact, called on the host exactly as the
//    step's kernels call it for one candidate pair: the listing walk of
//    talus::polyhedral::listing::count and ::fill (for_each_feature_pair
//    through world-frame cached poses), and the exact evaluation of listed
//    entries of talus::polyhedral::geometry::per_pair (feature_pair_contact).
//    One grain pair per iteration, cycling over 64 touching pairs: packing
//    neighbours face to face (the common contact of a Voronoi column), and
//    the same shapes at random poses (mostly corner and edge contacts).
//    These read the step's device views on the host, so they run only where
//    the default memory space is host-accessible (OpenMP, Serial).
//  * TwoGrainStep/*: whole steps of make_step_engine's step on scenes of
//    touching packing neighbours (one pair, or 64 pairs apart from each
//    other), a plain step against rebuild_now() and a step: the relisting
//    as the step pays for it, kernel launches, binning and the candidate
//    pair list included, on every thread.
#include <benchmark/benchmark.h>

#include <Kokkos_Core.hpp>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <kernels/constants.hpp>
#include <kernels/feature_distance.hpp>
#include <kernels/feature_pairs.hpp>
#include <kernels/polyhedral/clearance.hpp>
#include <kernels/polyhedral/feature_pair_contact.hpp>
#include <kernels/polyhedral/listing.hpp>
#include <kernels/polyhedral/world_frame.hpp>
#include <kernels/restitution.hpp>

#include "core/polyhedral_grains.hpp"
#include "core/simulation.hpp"
#include "core/voronoi_packing.hpp"

namespace {

using namespace talus;

// Configurations per benchmark: a power of two, so the cycle is a mask.
constexpr int kConfigurations = 256;

std::mt19937_64& random_engine() {
  static std::mt19937_64 engine(20261212);
  return engine;
}

Real uniform(Real lo, Real hi) { return std::uniform_real_distribution<Real>(lo, hi)(random_engine()); }

Vec3 random_point(Real half_extent) {
  return {uniform(-half_extent, half_extent), uniform(-half_extent, half_extent), uniform(-half_extent, half_extent)};
}

Vec3 random_direction() {
  std::normal_distribution<Real> normal(0, 1);
  const Vec3 v{normal(random_engine()), normal(random_engine()), normal(random_engine())};
  return v / norm(v);
}

Quat random_rotation() {
  std::normal_distribution<Real> normal(0, 1);
  return normalized(
      Quat{normal(random_engine()), normal(random_engine()), normal(random_engine()), normal(random_engine())});
}

// A unit vector perpendicular to the unit vector u.
Vec3 perpendicular(const Vec3& u) {
  const Vec3 axis = std::fabs(u.x) < Real(0.9) ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 p = cross(u, axis);
  return p / norm(p);
}

// ---------------------------------------------------------------------------
// Feature distances.

// Vertex–face: a point against a convex polygon of 4 to 7 sides (Voronoi
// faces have about 5), vertices on a circle of radius 1 at jittered angles
// (so the loop is convex and counter-clockwise about `normal`), the polygon
// turned and moved at random.
constexpr int kMaxSides = 7;
struct PolygonCase {
  Vec3 vertex[kMaxSides];
  int sides;
  Vec3 normal;
  Vec3 point;
};

// inside: the point projects into the polygon (the face-prism case a V–F
// contact needs); else it projects outside, and the routine also finds the
// nearest point of the boundary.
std::vector<PolygonCase> polygon_cases(bool inside) {
  std::vector<PolygonCase> cases(kConfigurations);
  for (PolygonCase& c : cases) {
    c.sides = 4 + static_cast<int>(random_engine()() % 4);
    const Quat q = random_rotation();
    const Vec3 centre = random_point(1);
    const Real step = 2 * kPi / c.sides;
    for (int k = 0; k < c.sides; ++k) {
      const Real angle = step * (k + uniform(-0.15, 0.15));
      c.vertex[k] = centre + rotate(q, Vec3{std::cos(angle), std::sin(angle), 0});
    }
    c.normal = rotate(q, Vec3{0, 0, 1});
    // Sides span at most 1.3 times 2 pi / 4, so every such polygon contains
    // the disc of radius cos(0.325 pi) > 0.5 about its centre; it lies in
    // the unit disc.
    const Real radius = inside ? uniform(0, 0.5) : uniform(1.1, 2.0);
    const Real angle = uniform(0, 2 * kPi);
    c.point = centre + rotate(q, Vec3{radius * std::cos(angle), radius * std::sin(angle), uniform(-0.1, 0.3)});
  }
  return cases;
}

void point_polygon(benchmark::State& state, bool inside) {
  const std::vector<PolygonCase> cases = polygon_cases(inside);
  int k = 0;
  for (auto _ : state) {
    const PolygonCase& c = cases[k];
    k = (k + 1) & (kConfigurations - 1);
    PointPolygonDistance d = point_polygon_distance(c.point, c.normal, c.sides, [&c](int v) { return c.vertex[v]; });
    benchmark::DoNotOptimize(d);
  }
  state.SetItemsProcessed(state.iterations());
}

// Edge–edge: two segments of lengths in [0.5, 1.5] near each other. The
// angle between them is random (skew), or the second is the first shifted
// sideways and along it and turned by `angle`: 1e-9 rad is below
// kParallelSine (the parallel branch, midpoint of the overlap), 1e-5 rad
// above it (the line–line solution of nearly parallel lines).
struct SegmentCase {
  Vec3 a0, a1, b0, b1, fallback;
};

std::vector<SegmentCase> segment_cases(Real angle) {
  std::vector<SegmentCase> cases(kConfigurations);
  for (SegmentCase& c : cases) {
    const Vec3 u = random_direction();
    c.a0 = random_point(1);
    c.a1 = c.a0 + uniform(0.5, 1.5) * u;
    const Vec3 side = perpendicular(u);
    // Turned about `side`, so that the lines are skew, not coplanar.
    const Vec3 w = angle < 0 ? random_direction() : std::cos(angle) * u + std::sin(angle) * cross(u, side);
    c.b0 = c.a0 + uniform(-0.5, 1.0) * u + uniform(0.01, 0.1) * side;
    c.b1 = c.b0 + uniform(0.5, 1.5) * w;
    // The step's fallback: the common perpendicular, or for parallel edges a
    // direction across them.
    const Vec3 perp = cross(c.a1 - c.a0, c.b1 - c.b0);
    c.fallback = edges_parallel(c.a1 - c.a0, c.b1 - c.b0) ? side : perp;
  }
  return cases;
}

void segment_segment(benchmark::State& state, Real angle) {
  const std::vector<SegmentCase> cases = segment_cases(angle);
  int k = 0;
  for (auto _ : state) {
    const SegmentCase& c = cases[k];
    k = (k + 1) & (kConfigurations - 1);
    SegmentSegmentDistance d = segment_segment_distance(c.a0, c.a1, c.b0, c.b1, c.fallback);
    benchmark::DoNotOptimize(d);
  }
  state.SetItemsProcessed(state.iterations());
}

// Vertex–edge and vertex–vertex: random points and segments in a cube of
// edge 2 (the fallback is never needed: points do not coincide).
struct PointCase {
  Vec3 p, a, b, fallback;
};

std::vector<PointCase> point_cases() {
  std::vector<PointCase> cases(kConfigurations);
  for (PointCase& c : cases) c = {random_point(1), random_point(1), random_point(1), random_direction()};
  return cases;
}

void point_segment(benchmark::State& state) {
  const std::vector<PointCase> cases = point_cases();
  int k = 0;
  for (auto _ : state) {
    const PointCase& c = cases[k];
    k = (k + 1) & (kConfigurations - 1);
    Real t;
    FeatureDistance d = point_segment_distance(c.p, c.a, c.b, c.fallback, t);
    benchmark::DoNotOptimize(d);
    benchmark::DoNotOptimize(t);
  }
  state.SetItemsProcessed(state.iterations());
}

void point_point(benchmark::State& state) {
  const std::vector<PointCase> cases = point_cases();
  int k = 0;
  for (auto _ : state) {
    const PointCase& c = cases[k];
    k = (k + 1) & (kConfigurations - 1);
    FeatureDistance d = point_point_distance(c.p, c.a, c.fallback);
    benchmark::DoNotOptimize(d);
  }
  state.SetItemsProcessed(state.iterations());
}

// ---------------------------------------------------------------------------
// Two rounded Voronoi grains in contact.

constexpr double kD = 0.002;              // Voronoi cell size d, m (the paper's column)
constexpr double kDensity = 2650;         // kg/m^3
constexpr double kMargin = 0.1 * kD;      // listing margin = skin, as the column runs (2 alpha)
constexpr double kOverlap = 0.005 * kD;   // deepest feature pair overlap of each configuration
constexpr int kGrainPairs = 64;           // touching grain pairs of the GrainPair benchmarks
constexpr double kPairSpacing = 10 * kD;  // configurations lie apart along x

Material grain_material() {
  const double kn = 1e6 * kDensity * 9.81 * kD * kD;  // the paper-equivalent stiffness (docs/contact_model.md)
  return Material{kn, 0.5 * kn, damping_ratio_from_restitution(0.2), 0.4};
}

// The deepest overlap over the listed feature pairs of grains i and j (the
// contact of every listed entry, as the step's geometry pass evaluates it).
struct DeepestOverlap {
  const ShapeTable& t;
  const GrainPose& gi;
  const GrainPose& gj;
  Real deepest = 0;
  KOKKOS_INLINE_FUNCTION void exact_test() {}
  KOKKOS_INLINE_FUNCTION void operator()(FeaturePairId id, const FeaturePairGeometry&) {
    const Real overlap = feature_pair_contact(t, gi, gj, id).overlap;
    if (overlap > deepest) deepest = overlap;
  }
};

// On the host where it reads the views, else in a one-thread kernel.
Real deepest_overlap(const ShapeTable& t, const GrainPose& gi, const GrainPose& gj) {
  const Real margin = kMargin;
  if constexpr (Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible) {
    DeepestOverlap visit{t, gi, gj};
    for_each_feature_pair(t, gi, gj, margin, visit);
    return visit.deepest;
  }
  Real deepest = 0;
  Kokkos::parallel_reduce(
      "talus::bench::deepest_overlap", Kokkos::RangePolicy<ExecSpace>(0, 1),
      KOKKOS_LAMBDA(const int, Real& d) {
        DeepestOverlap visit{t, gi, gj};
        for_each_feature_pair(t, gi, gj, margin, visit);
        if (visit.deepest > d) d = visit.deepest;
      },
      Kokkos::Max<Real>(deepest));
  return deepest;
}

// Is grain g of a packing of the prism [-half, half]^2 x [0, height] a cell
// cut by the prism's walls (a core vertex at r from a wall)?
bool cut_by_prism(const SceneDescription& scene, int g, double half, double height) {
  const GrainDescription& grain = scene.grains[g];
  const core::Shape& shape = scene.shapes[grain.shape_id];
  const Eigen::Quaterniond q(grain.orientation[0], grain.orientation[1], grain.orientation[2], grain.orientation[3]);
  const Eigen::Vector3d x(grain.position[0], grain.position[1], grain.position[2]);
  const double r = shape.sphero_radius, tie = 1e-6 * kD;
  for (const Eigen::Vector3d& v : shape.vertices) {
    const Eigen::Vector3d w = x + q * v;
    if (std::fabs(w.x()) >= half - r - tie || std::fabs(w.y()) >= half - r - tie || w.z() <= r + tie ||
        w.z() >= height - r - tie)
      return true;
  }
  return false;
}

// Where the two grains of a pair come from.
enum class Poses {
  Packing,  // neighbours of a Voronoi packing, pushed together along the line of their centres
  Random,   // the same two shapes, each turned at random, on a random direction
};

const char* poses_name(Poses poses) { return poses == Poses::Packing ? "packing_neighbours" : "random_poses"; }

// Centre distance below `start` along which the deepest overlap reaches
// kOverlap: walks down from start (where it must be below kOverlap) in steps
// of `stride`, no further than `lowest`, then bisects; -1 where none is found.
template <class OverlapAt>
double touching_distance(const OverlapAt& overlap_at, double start, double stride, double lowest) {
  double apart = start, close = start;
  if (overlap_at(start) >= kOverlap) return -1;
  while (overlap_at(close) < kOverlap) {
    apart = close;
    close -= stride;
    if (close < lowest) return -1;
  }
  for (int b = 0; b < 60; ++b) {
    const double mid = 0.5 * (apart + close);
    if (overlap_at(mid) < kOverlap)
      apart = mid;
    else
      close = mid;
  }
  return close;
}

// `pairs` touching grain pairs, whose deepest feature pair overlap is
// kOverlap, from a Voronoi packing of a 6 d cube (d = 2 mm, r = 0.1 d): the
// pairs of packing neighbours in ascending grain index order, taking whole
// cells (not cut by the cube's walls) whose surfaces meet at their packing
// poses (they touch after a push of at most 0.02 d along the line of their
// centres: cells that share a face). Each grain keeps its own shape;
// Poses::Random turns both at random and puts grain j on a random direction
// from grain i. Pair k is grains 2k, 2k + 1, grain 2k at x = k kPairSpacing
// (the same pairs for any `pairs`). Scene: no walls, no gravity.
SceneDescription touching_pairs_scene(int pairs, Poses poses) {
  random_engine().seed(1414);
  core::PackingParams params;
  params.section = core::CrossSection::square(6 * kD);
  params.height = 6 * kD;
  params.cell_size = kD;
  params.removal_fraction = 0;
  params.seed = 7;
  SceneDescription packing;
  packing.materials = {grain_material()};
  packing.gravity = {0, 0, 0};
  packing.skin = kMargin;
  add_voronoi_packing(packing, core::generate_voronoi_packing(params), kDensity);
  const ShapeTable table = make_shape_table(packing);

  SceneDescription scene = packing;
  scene.shapes.clear();
  scene.grains.clear();
  const int n = static_cast<int>(packing.grains.size());
  std::vector<bool> whole(n);
  for (int g = 0; g < n; ++g) whole[g] = !cut_by_prism(packing, g, 3 * kD, params.height);
  for (int a = 0; a < n && static_cast<int>(scene.grains.size()) < 2 * pairs; ++a)
    for (int b = a + 1; b < n && static_cast<int>(scene.grains.size()) < 2 * pairs; ++b) {
      if (!whole[a] || !whole[b]) continue;
      const GrainDescription& ga = packing.grains[a];
      const GrainDescription& gb = packing.grains[b];
      const Vec3 xa{ga.position[0], ga.position[1], ga.position[2]};
      const Vec3 xb{gb.position[0], gb.position[1], gb.position[2]};
      const double reach =
          core::bounding_radius(packing.shapes[ga.shape_id]) + core::bounding_radius(packing.shapes[gb.shape_id]);
      const double gap = norm(xb - xa);
      if (gap >= reach) continue;
      auto quat = [](const GrainDescription& g) {
        return Quat{g.orientation[0], g.orientation[1], g.orientation[2], g.orientation[3]};
      };
      const Quat qa = quat(ga), qb = quat(gb);
      const Vec3 u = (xb - xa) / gap;
      auto overlap_at = [&](const Quat& qi, const Quat& qj, const Vec3& along, double distance) {
        return deepest_overlap(table, GrainPose{xa, qi, ga.shape_id},
                               GrainPose{xa + distance * along, qj, gb.shape_id});
      };
      const double neighbours = touching_distance([&](double distance) { return overlap_at(qa, qb, u, distance); }, gap,
                                                  0.001 * kD, gap - 0.02 * kD);
      if (neighbours < 0) continue;
      Quat qi = qa, qj = qb;
      Vec3 along = u;
      double distance = neighbours;
      if (poses == Poses::Random) {
        qi = random_rotation();
        qj = random_rotation();
        along = random_direction();
        distance =
            touching_distance([&](double d) { return overlap_at(qi, qj, along, d); }, reach, 0.01 * kD, 0.2 * reach);
        if (distance < 0) throw std::runtime_error("touching_pairs_scene: no contact found along a direction");
      }
      const int k = static_cast<int>(scene.grains.size()) / 2;
      const Vec3 xi{k * kPairSpacing, 0, 0};
      const Vec3 xj = xi + distance * along;
      GrainDescription gi = ga, gj = gb;
      gi.shape_id = static_cast<int>(scene.shapes.size());
      gj.shape_id = gi.shape_id + 1;
      gi.position = {xi.x, xi.y, xi.z};
      gi.orientation = {qi.w, qi.x, qi.y, qi.z};
      gj.position = {xj.x, xj.y, xj.z};
      gj.orientation = {qj.w, qj.x, qj.y, qj.z};
      scene.shapes.push_back(packing.shapes[ga.shape_id]);
      scene.shapes.push_back(packing.shapes[gb.shape_id]);
      scene.grains.push_back(gi);
      scene.grains.push_back(gj);
    }
  if (static_cast<int>(scene.grains.size()) < 2 * pairs)
    throw std::runtime_error("touching_pairs_scene: the packing has fewer neighbour pairs than asked for");
  scene.domain_lo = {-5 * kD, -5 * kD, -5 * kD};
  scene.domain_hi = {pairs * kPairSpacing + 5 * kD, 5 * kD, 5 * kD};
  return scene;
}

// The step's view of the scene: grain state, shape table and the world-frame
// cache at the grains' poses; and, per grain pair, the entries its listing
// gives, all of them and those a step right after the listing evaluates
// exactly (separation within r_i + r_j: the others are skipped by their
// clearance until the grains move).
struct GrainPairFixture {
  SceneDescription scene;
  GrainState grains;
  ShapeTable table;
  WorldFrameCache cache;
  std::vector<int> listed_begin{0}, near_begin{0};
  DeviceView<FeaturePairId*> listed, near;
  long exact_tests = 0, contacts = 0;

  explicit GrainPairFixture(Poses poses) : scene(touching_pairs_scene(kGrainPairs, poses)) {
    grains = make_grain_state(scene);
    table = make_shape_table(scene);
    cache = polyhedral::make_world_frame_cache(grains, table);
    polyhedral::refresh_world_frame(grains, table, cache);
    Kokkos::fence();
    // The listing of each pair through the fill pass's writer; an entry is
    // evaluated right after the listing where its clearance is <= 0.
    std::vector<FeaturePairId> all, within;
    for (int k = 0; k < kGrainPairs; ++k) {
      const GrainPose gi = pose(2 * k), gj = pose(2 * k + 1);
      const FeaturePairCounter count = count_feature_pairs(table, gi, gj, kMargin);
      exact_tests += count.exact_tests;
      DeviceView<FeaturePairId*> ids("bench_ids", count.listed);
      DeviceView<int*> pair_of("bench_pair_of", count.listed);
      DeviceView<Real*> clearance("bench_clearance", count.listed);
      polyhedral::FeaturePairListWriter writer{
          ids, pair_of, clearance, k, polyhedral::skip_reach(table, gi.shape, gj.shape), 0};
      for_each_feature_pair(table, gi, gj, kMargin, writer);
      for (int m = 0; m < count.listed; ++m) {
        all.push_back(ids(m));
        if (clearance(m) <= 0) within.push_back(ids(m));
        if (feature_pair_contact(table, gi, gj, ids(m)).overlap > 0) ++contacts;
      }
      listed_begin.push_back(static_cast<int>(all.size()));
      near_begin.push_back(static_cast<int>(within.size()));
    }
    listed = detail::to_device("bench_listed_ids", all);
    near = detail::to_device("bench_near_ids", within);
  }

  GrainPose pose(int i) const { return cached_pose(grains, table, cache, i); }
  double per_pair(long n) const { return double(n) / kGrainPairs; }
  // Mean core features per grain.
  template <class Count>
  double per_grain(const Count& count) const {
    double sum = 0;
    for (const core::Shape& shape : scene.shapes) sum += static_cast<double>(count(shape));
    return sum / scene.shapes.size();
  }
};

// The fixtures hold device views: built on first use, released before
// Kokkos is finalized.
std::unique_ptr<GrainPairFixture> fixtures[2];

const GrainPairFixture& grain_pairs(Poses poses) {
  std::unique_ptr<GrainPairFixture>& f = fixtures[poses == Poses::Packing ? 0 : 1];
  if (!f) f = std::make_unique<GrainPairFixture>(poses);
  return *f;
}

bool host_reads_device_views(benchmark::State& state) {
  if (Kokkos::SpaceAccessibility<Kokkos::HostSpace, MemSpace>::accessible) return true;
  state.SkipWithError("the grain pair routines are called on the host: needs a host-accessible memory space");
  return false;
}

void grain_pair_counters(benchmark::State& state, const GrainPairFixture& f) {
  state.counters["listed_per_pair"] = f.per_pair(f.listed_begin.back());
  state.counters["near_per_pair"] = f.per_pair(f.near_begin.back());
  state.counters["contacts_per_pair"] = f.per_pair(f.contacts);
  state.counters["exact_tests_per_pair"] = f.per_pair(f.exact_tests);
  state.counters["vertices_per_grain"] = f.per_grain([](const core::Shape& s) { return s.vertices.size(); });
  state.counters["edges_per_grain"] = f.per_grain([](const core::Shape& s) { return s.edges.size(); });
  state.counters["faces_per_grain"] = f.per_grain([](const core::Shape& s) { return s.faces.size(); });
}

// The body of talus::polyhedral::listing::count for one candidate pair: the
// listing walk with its bounding-sphere culls and exact tests, counting.
void grain_pair_count(benchmark::State& state, Poses poses) {
  if (!host_reads_device_views(state)) return;
  const GrainPairFixture& f = grain_pairs(poses);
  int k = 0;
  for (auto _ : state) {
    FeaturePairCounter c = count_feature_pairs(f.table, f.pose(2 * k), f.pose(2 * k + 1), kMargin);
    benchmark::DoNotOptimize(c);
    k = (k + 1) & (kGrainPairs - 1);
  }
  state.SetItemsProcessed(state.iterations());
  grain_pair_counters(state, f);
}

// The body of talus::polyhedral::listing::fill for one candidate pair: the
// same walk writing id, grain pair and clearance of every entry.
void grain_pair_fill(benchmark::State& state, Poses poses) {
  if (!host_reads_device_views(state)) return;
  const GrainPairFixture& f = grain_pairs(poses);
  int most = 0;
  for (int k = 0; k < kGrainPairs; ++k) most = std::max(most, f.listed_begin[k + 1] - f.listed_begin[k]);
  DeviceView<FeaturePairId*> ids("bench_fill_ids", most);
  DeviceView<int*> pair_of("bench_fill_pair", most);
  DeviceView<Real*> clearance("bench_fill_clearance", most);
  int k = 0;
  for (auto _ : state) {
    const GrainPose gi = f.pose(2 * k), gj = f.pose(2 * k + 1);
    polyhedral::FeaturePairListWriter writer{
        ids, pair_of, clearance, k, polyhedral::skip_reach(f.table, gi.shape, gj.shape), 0};
    for_each_feature_pair(f.table, gi, gj, kMargin, writer);
    benchmark::DoNotOptimize(writer.next);
    benchmark::ClobberMemory();
    k = (k + 1) & (kGrainPairs - 1);
  }
  state.SetItemsProcessed(state.iterations());
  grain_pair_counters(state, f);
}

// The exact evaluations of talus::polyhedral::geometry::per_pair for one
// grain pair: feature_pair_contact (the exclusive rule, the distance, the
// contact geometry) of each entry of `ids` in list order. items/s counts
// entries.
void grain_pair_evaluate(benchmark::State& state, Poses poses, bool near_only) {
  if (!host_reads_device_views(state)) return;
  const GrainPairFixture& f = grain_pairs(poses);
  const DeviceView<FeaturePairId*> ids = near_only ? f.near : f.listed;
  const std::vector<int>& begin = near_only ? f.near_begin : f.listed_begin;
  int k = 0;
  long entries = 0;
  for (auto _ : state) {
    const GrainPose gi = f.pose(2 * k), gj = f.pose(2 * k + 1);
    int touching = 0;
    for (int m = begin[k]; m < begin[k + 1]; ++m) {
      Real separation;
      PolyhedralContactGeometry c = feature_pair_contact(f.table, gi, gj, ids(m), separation);
      benchmark::DoNotOptimize(c);
      benchmark::DoNotOptimize(separation);
      touching += c.overlap > 0;
    }
    benchmark::DoNotOptimize(touching);
    entries += begin[k + 1] - begin[k];
    k = (k + 1) & (kGrainPairs - 1);
  }
  state.SetItemsProcessed(entries);
  state.counters["grain_pairs_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  grain_pair_counters(state, f);
}

// ---------------------------------------------------------------------------
// Whole steps on touching grain pairs (state.range(0) pairs, apart from each
// other), through make_step_engine's step with friction and damping and
// without energy tracking. The time step is 1e-3 of the column's
// (0.035 sqrt(m / Kn)) so that every pair stays in contact, with the same
// feature pairs skipped, through all the timed steps; the work of a step does
// not depend on dt. rebuild_now() relists as a grain moving past skin / 2
// would: bins, candidate pairs, world frame, feature pair count, scan and
// fill, history carry and clearances.
void two_grain_step(benchmark::State& state, bool relist) {
  const int pairs = static_cast<int>(state.range(0));
  const SceneDescription scene = touching_pairs_scene(pairs, Poses::Packing);
  SimulationSettings settings;
  settings.track_energy = false;
  settings.time_step = 1e-3 * 0.035 * std::sqrt(lightest_mass(scene) / grain_material().normal_stiffness);
  BuiltStep built = make_step_engine(scene, settings);
  StepEngine& engine = *built.engine;
  engine.advance(10);  // the first listing and evaluations, untimed
  Kokkos::fence();
  const ContactWork before = engine.contact_work();
  for (auto _ : state) {
    if (relist) engine.rebuild_now();
    engine.advance(1);
    Kokkos::fence();
  }
  const ContactWork after = engine.contact_work();
  const double steps = static_cast<double>(state.iterations());
  state.SetItemsProcessed(state.iterations() * pairs);  // grain pairs per second
  state.counters["listings_per_step"] = (after.feature_listings - before.feature_listings) / steps;
  state.counters["exact_evaluations_per_step"] = (after.exact_evaluations - before.exact_evaluations) / steps;
  const EnergyReport r = engine.energy();
  state.counters["touching_pairs"] = r.pair_contacts;
  state.counters["candidate_pairs"] = engine.pair_count();
  state.SetLabel(engine.physics_name());
}

}  // namespace

int main(int argc, char** argv) {
  Kokkos::ScopeGuard kokkos(argc, argv);
  benchmark::RegisterBenchmark("FeatureDistance/vertex_face/point_polygon_inside", point_polygon, true);
  benchmark::RegisterBenchmark("FeatureDistance/vertex_face/point_polygon_outside", point_polygon, false);
  benchmark::RegisterBenchmark("FeatureDistance/edge_edge/skew", segment_segment, Real(-1));
  benchmark::RegisterBenchmark("FeatureDistance/edge_edge/near_parallel_1e-5rad", segment_segment, Real(1e-5));
  benchmark::RegisterBenchmark("FeatureDistance/edge_edge/parallel_1e-9rad", segment_segment, Real(1e-9));
  benchmark::RegisterBenchmark("FeatureDistance/vertex_edge/point_segment", point_segment);
  benchmark::RegisterBenchmark("FeatureDistance/vertex_vertex/point_point", point_point);
  for (const Poses poses : {Poses::Packing, Poses::Random}) {
    const std::string suffix = std::string("/") + poses_name(poses);
    benchmark::RegisterBenchmark(("GrainPair/list_count" + suffix).c_str(), grain_pair_count, poses)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("GrainPair/list_fill" + suffix).c_str(), grain_pair_fill, poses)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("GrainPair/evaluate_listed" + suffix).c_str(), grain_pair_evaluate, poses, false)
        ->Unit(benchmark::kMicrosecond);
    benchmark::RegisterBenchmark(("GrainPair/evaluate_near" + suffix).c_str(), grain_pair_evaluate, poses, true)
        ->Unit(benchmark::kMicrosecond);
  }
  for (const bool relist : {false, true})
    benchmark::RegisterBenchmark(relist ? "TwoGrainStep/rebuild_now_and_step" : "TwoGrainStep/step", two_grain_step,
                                 relist)
        ->Arg(1)
        ->Arg(kGrainPairs)
        ->Unit(benchmark::kMicrosecond)
        ->UseRealTime();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  for (auto& f : fixtures) f.reset();
  return 0;
}
