#include "app/analysis/runout.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

namespace talus::analysis {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

// Union-find with path halving; the root of a set is its smallest index so
// the result does not depend on the order of unions.
struct DisjointSets {
  std::vector<std::size_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

}  // namespace

std::vector<unsigned char> deposit_membership(const std::vector<GrainPoint>& grains, const DepositRule& rule) {
  const std::size_t n = grains.size();
  std::vector<unsigned char> member(n, 0);
  if (n == 0) return member;
  if (!(rule.link_factor > 0.0)) throw std::invalid_argument("DepositRule.link_factor must be > 0");

  double max_radius = 0.0;
  for (const auto& g : grains) {
    if (!std::isfinite(g.x) || !std::isfinite(g.y) || !std::isfinite(g.z) || !(g.radius >= 0.0))
      throw std::invalid_argument("deposit_membership: a grain has a non-finite position or negative radius");
    max_radius = std::max(max_radius, g.radius);
  }
  // A cell of the largest possible link length: linked grains lie in
  // neighbouring cells.
  const double cell = std::max(rule.link_factor * 2.0 * max_radius, 1e-12);
  auto key = [](long long i, long long j, long long k) {
    return (i * 73856093LL) ^ (j * 19349663LL) ^ (k * 83492791LL);
  };
  std::unordered_map<long long, std::vector<std::size_t>> cells;
  cells.reserve(n);
  std::vector<long long> ci(n), cj(n), ck(n);
  for (std::size_t a = 0; a < n; ++a) {
    ci[a] = static_cast<long long>(std::floor(grains[a].x / cell));
    cj[a] = static_cast<long long>(std::floor(grains[a].y / cell));
    ck[a] = static_cast<long long>(std::floor(grains[a].z / cell));
    cells[key(ci[a], cj[a], ck[a])].push_back(a);
  }
  DisjointSets sets(n);
  for (std::size_t a = 0; a < n; ++a) {
    for (long long di = -1; di <= 1; ++di)
      for (long long dj = -1; dj <= 1; ++dj)
        for (long long dk = -1; dk <= 1; ++dk) {
          auto it = cells.find(key(ci[a] + di, cj[a] + dj, ck[a] + dk));
          if (it == cells.end()) continue;
          for (std::size_t b : it->second) {
            if (b <= a) continue;
            // Hash collisions may put far cells together: the distance test decides.
            const double dx = grains[a].x - grains[b].x, dy = grains[a].y - grains[b].y,
                         dz = grains[a].z - grains[b].z;
            const double link = rule.link_factor * (grains[a].radius + grains[b].radius);
            if (dx * dx + dy * dy + dz * dz < link * link) sets.unite(a, b);
          }
        }
  }
  std::vector<std::size_t> size(n, 0);
  for (std::size_t a = 0; a < n; ++a) ++size[sets.find(a)];
  // Largest cluster; ties go to the smallest root, so the choice is deterministic.
  const std::size_t deposit_root =
      static_cast<std::size_t>(std::max_element(size.begin(), size.end()) - size.begin());
  for (std::size_t a = 0; a < n; ++a) member[a] = sets.find(a) == deposit_root ? 1 : 0;
  return member;
}

double runout_along(const std::vector<GrainPoint>& grains, const std::vector<unsigned char>& in_deposit,
                    double axis_x, double axis_y, double theta) {
  if (in_deposit.size() != grains.size())
    throw std::invalid_argument("runout_along: membership flags and grains differ in length");
  const double ux = std::cos(theta), uy = std::sin(theta);
  double farthest = -1.0;
  for (std::size_t a = 0; a < grains.size(); ++a) {
    if (!in_deposit[a]) continue;
    const double dx = grains[a].x - axis_x, dy = grains[a].y - axis_y;
    const double along = dx * ux + dy * uy;      // centre's projection on the ray
    const double across = dx * uy - dy * ux;     // its distance from the ray's line
    const double r = grains[a].radius;
    if (std::fabs(across) > r) continue;         // the disc misses the line
    const double exit = along + std::sqrt(r * r - across * across);  // where the ray leaves the disc
    if (exit > 0.0) farthest = std::max(farthest, exit);
  }
  return farthest < 0.0 ? std::numeric_limits<double>::quiet_NaN() : farthest;
}

double runout_in_sector(const std::vector<GrainPoint>& grains, const std::vector<unsigned char>& in_deposit,
                        double axis_x, double axis_y, double theta, double half_width, double quantile) {
  if (in_deposit.size() != grains.size())
    throw std::invalid_argument("runout_in_sector: membership flags and grains differ in length");
  if (!(half_width > 0.0) || !(quantile > 0.0 && quantile <= 1.0))
    throw std::invalid_argument("runout_in_sector: half_width must be > 0 and the quantile in (0, 1]");
  std::vector<double> outer;
  for (std::size_t a = 0; a < grains.size(); ++a) {
    if (!in_deposit[a]) continue;
    const double dx = grains[a].x - axis_x, dy = grains[a].y - axis_y;
    // Angle between the centre's direction and theta, in [0, pi].
    const double off = std::fabs(std::remainder(std::atan2(dy, dx) - theta, kTwoPi));
    if (off <= half_width) outer.push_back(std::hypot(dx, dy) + grains[a].radius);
  }
  if (outer.empty()) return std::numeric_limits<double>::quiet_NaN();
  const std::size_t rank = static_cast<std::size_t>(std::ceil(quantile * static_cast<double>(outer.size())));
  const std::size_t k = std::min(outer.size(), std::max<std::size_t>(rank, 1)) - 1;
  std::nth_element(outer.begin(), outer.begin() + static_cast<std::ptrdiff_t>(k), outer.end());
  return outer[k];
}

std::vector<double> polar_histogram(const std::vector<GrainPoint>& grains, double axis_x, double axis_y,
                                    int bins) {
  if (bins <= 0) throw std::invalid_argument("polar_histogram: bins must be positive");
  std::vector<double> fraction(static_cast<std::size_t>(bins), 0.0);
  if (grains.empty()) return fraction;
  const double width = kTwoPi / bins;
  for (const auto& g : grains) {
    double phi = std::atan2(g.y - axis_y, g.x - axis_x);
    if (phi <= 0.0) phi += kTwoPi;  // (0, 2 pi]: bin k holds (k w, (k+1) w]
    int k = static_cast<int>(std::ceil(phi / width)) - 1;
    k = std::clamp(k, 0, bins - 1);
    fraction[static_cast<std::size_t>(k)] += 1.0;
  }
  for (auto& f : fraction) f /= static_cast<double>(grains.size());
  return fraction;
}

HeightMap deposit_height_map(const std::vector<GrainPoint>& grains, const std::vector<unsigned char>& in_deposit,
                             double cell) {
  if (!(cell > 0.0)) throw std::invalid_argument("deposit_height_map: cell size must be > 0");
  if (in_deposit.size() != grains.size())
    throw std::invalid_argument("deposit_height_map: membership flags and grains differ in length");
  HeightMap map;
  map.cell = cell;
  double x_lo = std::numeric_limits<double>::infinity(), y_lo = x_lo, x_hi = -x_lo, y_hi = -x_lo;
  for (std::size_t a = 0; a < grains.size(); ++a) {
    if (!in_deposit[a]) continue;
    x_lo = std::min(x_lo, grains[a].x);
    x_hi = std::max(x_hi, grains[a].x);
    y_lo = std::min(y_lo, grains[a].y);
    y_hi = std::max(y_hi, grains[a].y);
  }
  if (!(x_hi >= x_lo)) return map;  // no deposit grain
  map.x0 = std::floor(x_lo / cell) * cell;
  map.y0 = std::floor(y_lo / cell) * cell;
  map.nx = static_cast<int>(std::floor((x_hi - map.x0) / cell)) + 1;
  map.ny = static_cast<int>(std::floor((y_hi - map.y0) / cell)) + 1;
  map.top.assign(static_cast<std::size_t>(map.nx) * static_cast<std::size_t>(map.ny),
                 std::numeric_limits<double>::quiet_NaN());
  for (std::size_t a = 0; a < grains.size(); ++a) {
    if (!in_deposit[a]) continue;
    const int i = std::min(map.nx - 1, static_cast<int>(std::floor((grains[a].x - map.x0) / cell)));
    const int j = std::min(map.ny - 1, static_cast<int>(std::floor((grains[a].y - map.y0) / cell)));
    double& top = map.top[static_cast<std::size_t>(j) * map.nx + i];
    const double grain_top = grains[a].z + grains[a].radius;
    if (std::isnan(top) || grain_top > top) top = grain_top;
  }
  return map;
}

DirectionMeasures measure_direction(double theta, double R_i, double R_inf, double height, double R_equiv,
                                    double grain_size, const ScalingParameters& s) {
  if (!(R_i > 0.0) || !(R_equiv > 0.0) || !(grain_size > 0.0) || !(height > 0.0))
    throw std::invalid_argument("measure_direction: R_i, R_equiv, grain size and height must be positive");
  if (!(s.mu_w + s.beta * s.mu_p > 0.0))
    throw std::invalid_argument("measure_direction: mu_w + beta mu_p must be positive");
  DirectionMeasures m{};
  m.theta = theta;
  m.R_i = R_i;
  m.R_inf = R_inf;
  m.alpha = height / R_i;
  m.alpha_eff = m.alpha * std::sqrt(1.0 / (s.mu_w + s.beta * s.mu_p));
  m.Rn = (R_inf - R_i) / R_i;
  m.Rt = (R_inf - R_i) / R_equiv;
  const double relative_size = R_i / grain_size;
  m.fss_y = m.Rt * std::pow(relative_size, s.beta1 / s.nu);
  if (s.alpha_c_inf) m.fss_x = (m.alpha_eff - *s.alpha_c_inf) * std::pow(relative_size, 1.0 / s.nu);
  return m;
}

}  // namespace talus::analysis
