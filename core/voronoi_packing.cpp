#include "core/voronoi_packing.hpp"

#include "core/convex_hull.hpp"
#include "core/erosion.hpp"

#include <voro++/voro++.hh>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

namespace talus::core {
namespace {

// Uniform in [0, 1) from the top 53 bits: identical on every platform.
double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// Uniform integer in [0, n) by rejection (no modulo bias), portable.
std::uint64_t uniform_index(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t max = std::numeric_limits<std::uint64_t>::max();
  const std::uint64_t limit = max - (max % n + 1) % n;  // largest multiple of n, minus 1
  std::uint64_t x = rng();
  while (x > limit) x = rng();
  return x % n;
}

struct Prism {
  Eigen::Vector2d lo, hi;  // cross-section bounding box
  double height;
};

Prism bounds_of(const PackingParams& p) {
  Prism b{p.section.vertices()[0], p.section.vertices()[0], p.height};
  for (const auto& v : p.section.vertices()) {
    b.lo = b.lo.cwiseMin(v);
    b.hi = b.hi.cwiseMax(v);
  }
  return b;
}

}  // namespace

static Tessellation tessellate_with(const PackingParams& p, std::mt19937_64& rng);

void validate(const PackingParams& p) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("PackingParams: " + what); };
  if (!(p.height > 0.0) || !std::isfinite(p.height)) bad("height must be finite and > 0");
  if (!(p.cell_size > 0.0) || !std::isfinite(p.cell_size)) bad("cell_size must be finite and > 0");
  if (!(p.sphero_ratio > 0.0 && p.sphero_ratio < 0.5)) bad("sphero_ratio must be in (0, 0.5)");
  if (!(p.removal_fraction >= 0.0 && p.removal_fraction < 1.0)) bad("removal_fraction must be in [0, 1)");
  if (!(p.jitter > 0.0 && p.jitter <= 1.0)) bad("jitter must be in (0, 1]");
  const Prism b = bounds_of(p);
  const double cubes = std::ceil((b.hi.x() - b.lo.x()) / p.cell_size) *
                       std::ceil((b.hi.y() - b.lo.y()) / p.cell_size) * std::ceil(p.height / p.cell_size);
  if (cubes > 2e8) bad("more than 2e8 lattice cubes: cell_size too small for the prism");
  if (p.height < p.cell_size) bad("height must be at least one cell_size");
}

Tessellation tessellate_prism(const PackingParams& p) {
  std::mt19937_64 rng(p.seed);
  return tessellate_with(p, rng);
}

// Draws the seeds from `rng` (left positioned after them) and tessellates.
static Tessellation tessellate_with(const PackingParams& p, std::mt19937_64& rng) {
  validate(p);
  const Prism b = bounds_of(p);
  const double d = p.cell_size;
  const int nx = static_cast<int>(std::ceil((b.hi.x() - b.lo.x()) / d));
  const int ny = static_cast<int>(std::ceil((b.hi.y() - b.lo.y()) / d));
  const int nz = static_cast<int>(std::ceil(b.height / d));

  Tessellation t;
  t.prism_volume = p.section.area() * p.height;
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        const double ux = uniform01(rng);
        const double uy = uniform01(rng);
        const double uz = uniform01(rng);
        const Eigen::Vector3d s(b.lo.x() + d * (i + 0.5 + p.jitter * (ux - 0.5)),
                                b.lo.y() + d * (j + 0.5 + p.jitter * (uy - 0.5)),
                                d * (k + 0.5 + p.jitter * (uz - 0.5)));
        if (s.z() < b.height && s.x() < b.hi.x() && s.y() < b.hi.y() && p.section.contains(s.head<2>()))
          t.seeds.push_back(s);
      }
  if (t.seeds.empty()) throw std::invalid_argument("tessellate_prism: no seed fell inside the prism");

  // About 5 seeds per voro++ block (voro++'s recommendation).
  const double block = 1.7 * d;
  auto blocks = [&](double len) { return std::max(1, static_cast<int>(std::ceil(len / block))); };
  voro::container con(b.lo.x(), b.hi.x(), b.lo.y(), b.hi.y(), 0.0, b.height, blocks(b.hi.x() - b.lo.x()),
                      blocks(b.hi.y() - b.lo.y()), blocks(b.height), false, false, false, 8);
  // Prism side walls, except those that coincide with the container's box.
  std::vector<voro::wall_plane> walls;
  const int ne = static_cast<int>(p.section.vertices().size());
  walls.reserve(static_cast<std::size_t>(ne));
  const double tol = 1e-12 * (b.hi - b.lo).norm();
  for (int e = 0; e < ne; ++e) {
    const Eigen::Vector2d n = p.section.edge_normal(e);
    const double o = p.section.edge_offset(e);
    const bool on_box = (std::abs(n.x() - 1.0) < 1e-15 && std::abs(o - b.hi.x()) < tol) ||
                        (std::abs(n.x() + 1.0) < 1e-15 && std::abs(o + b.lo.x()) < tol) ||
                        (std::abs(n.y() - 1.0) < 1e-15 && std::abs(o - b.hi.y()) < tol) ||
                        (std::abs(n.y() + 1.0) < 1e-15 && std::abs(o + b.lo.y()) < tol);
    if (!on_box) walls.emplace_back(n.x(), n.y(), 0.0, o, -7 - e);
  }
  for (auto& w : walls) con.add_wall(w);
  for (std::size_t i = 0; i < t.seeds.size(); ++i)
    con.put(static_cast<int>(i), t.seeds[i].x(), t.seeds[i].y(), t.seeds[i].z());

  // voro++ computes the cells serially; turning them into Shapes (checks
  // included) runs in threads with OpenMP, into per-seed slots.
  std::vector<RawCell> by_id(t.seeds.size());
  std::vector<Polyhedron> raw(t.seeds.size());
  std::vector<std::string> why(t.seeds.size(), "voro++ computed no cell for the seed");
  voro::c_loop_all loop(con);
  voro::voronoicell_neighbor c;
  if (loop.start()) do {
      if (!con.compute_cell(c, loop)) continue;
      const auto id = static_cast<std::size_t>(loop.pid());
      by_id[id].id = loop.pid();
      by_id[id].seed = t.seeds[id];
      by_id[id].volume = c.volume();
      raw[id] = polyhedron_from_voro_cell(c, t.seeds[id]);
      why[id].clear();
    } while (loop.inc());
  const long n = static_cast<long>(t.seeds.size());
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 64)
#endif
  for (long i = 0; i < n; ++i) {
    const auto id = static_cast<std::size_t>(i);
    if (!why[id].empty()) continue;
    try {
      by_id[id].cell = make_polyhedron_shape(std::move(raw[id].vertices), raw[id].loops, 0.0);
    } catch (const std::exception& e) {
      why[id] = e.what();
    }
  }
  t.cells.reserve(t.seeds.size());
  for (std::size_t i = 0; i < by_id.size(); ++i) {
    if (why[i].empty()) t.cells.push_back(std::move(by_id[i]));
    else t.invalid.emplace_back(static_cast<int>(i), why[i]);
  }
  std::sort(t.invalid.begin(), t.invalid.end());
  return t;
}

Packing generate_voronoi_packing(const PackingParams& p) {
  std::mt19937_64 rng(p.seed);
  Tessellation t = tessellate_with(p, rng);
  Packing out;
  out.params = p;
  out.cell_count = static_cast<int>(t.seeds.size());
  out.prism_volume = t.prism_volume;
  for (const auto& [id, reason] : t.invalid) out.rejected.push_back({id, 0.0, "raw Voronoi cell: " + reason});
  const double r = p.sphero_ratio * p.cell_size;

  // Each cell becomes a grain independently (threads when built with
  // OpenMP); results land in per-cell slots, so the order, and the packing,
  // do not depend on the thread count.
  const long ncells = static_cast<long>(t.cells.size());
  std::vector<Grain> slot(t.cells.size());
  std::vector<std::string> why(t.cells.size());
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 64)
#endif
  for (long i = 0; i < ncells; ++i) {
    const RawCell& rc = t.cells[static_cast<std::size_t>(i)];
    std::string& reason = why[static_cast<std::size_t>(i)];
    try {
      ErosionResult eroded = erode(rc.cell, r);
      if (!eroded.shape) {
        reason = eroded.reason;
        continue;
      }
      BodyFrameShape body = to_body_frame(*eroded.shape);
      if (!(body.mass.principal_moments.minCoeff() > 0.0) || !body.mass.inertia.allFinite()) {
        reason = "inertia not positive-definite";
        continue;
      }
      Grain& g = slot[static_cast<std::size_t>(i)];
      g.cell_id = rc.id;
      g.shape = std::move(body.shape);
      g.position = body.position;
      g.orientation = body.orientation;
      g.mass = body.mass;
    } catch (const std::exception& e) {
      reason = std::string("grain construction failed: ") + e.what();
    }
  }
  std::vector<Grain> valid;
  valid.reserve(t.cells.size());
  for (std::size_t i = 0; i < t.cells.size(); ++i) {
    out.cell_volume_sum += t.cells[i].volume;
    if (why[i].empty()) valid.push_back(std::move(slot[i]));
    else out.rejected.push_back({t.cells[i].id, t.cells[i].volume, why[i]});
  }
  std::sort(out.rejected.begin(), out.rejected.end(),
            [](const RejectedCell& a, const RejectedCell& b) { return a.cell_id < b.cell_id; });

  // Removal: the same engine, continued after the seed draws.
  const std::size_t n = valid.size();
  const std::size_t remove = static_cast<std::size_t>(std::llround(p.removal_fraction * static_cast<double>(n)));
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  for (std::size_t i = 0; i < remove; ++i) {
    const std::size_t j = i + static_cast<std::size_t>(uniform_index(rng, n - i));
    std::swap(order[i], order[j]);
  }
  std::vector<char> keep(n, 1);
  for (std::size_t i = 0; i < remove; ++i) keep[order[i]] = 0;
  out.removed_count = static_cast<int>(remove);
  out.grains.reserve(n - remove);
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) out.grains.push_back(std::move(valid[i]));
  return out;
}

}  // namespace talus::core
