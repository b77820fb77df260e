#include "core/random_placement.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace talus::core {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kCellsPerAxis = std::int64_t{1} << 20;  // cell indices fit 21 bits of a key
}  // namespace

FillRegion FillRegion::box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  FillRegion r;
  r.kind = Kind::Box;
  r.lo = lo;
  r.hi = hi;
  return r;
}

FillRegion FillRegion::cylinder(const Eigen::Vector2d& axis, double radius, double bottom, double top) {
  FillRegion r;
  r.kind = Kind::Cylinder;
  r.axis = axis;
  r.radius = radius;
  r.bottom = bottom;
  r.top = top;
  r.lo = Eigen::Vector3d(axis.x() - radius, axis.y() - radius, bottom);
  r.hi = Eigen::Vector3d(axis.x() + radius, axis.y() + radius, top);
  return r;
}

double FillRegion::volume() const {
  if (kind == Kind::Cylinder) return kPi * radius * radius * (top - bottom);
  return (hi - lo).prod();
}

bool FillRegion::fits(double r) const {
  if (kind == Kind::Cylinder) return r <= radius && 2 * r <= top - bottom;
  return ((hi - lo).array() >= 2 * r).all();
}

bool FillRegion::holds(const Eigen::Vector3d& c, double r) const {
  if (kind == Kind::Cylinder)
    return (c.head<2>() - axis).norm() <= radius - r && c.z() >= bottom + r && c.z() <= top - r;
  return ((c.array() - r) >= lo.array()).all() && ((c.array() + r) <= hi.array()).all();
}

double uniform01(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

Eigen::Quaterniond uniform_rotation(std::mt19937_64& rng) {
  const double u1 = uniform01(rng), u2 = uniform01(rng), u3 = uniform01(rng);
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  Eigen::Quaterniond q(b * std::cos(2 * kPi * u3), a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2),
                       b * std::sin(2 * kPi * u3));
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // q and -q are one rotation
  return q;
}

SpherePlacement::SpherePlacement(const FillRegion& region, double largest_radius)
    : region_(region), largest_radius_(largest_radius), origin_(region.lo) {
  if (!(largest_radius > 0.0)) throw std::invalid_argument("sphere placement: the largest radius must be positive");
  const double extent = (region.hi - region.lo).maxCoeff();
  cell_size_ = std::max(2.0 * largest_radius, extent / static_cast<double>(kCellsPerAxis - 2));
}

Eigen::Vector3i SpherePlacement::cell_of(const Eigen::Vector3d& c) const {
  const Eigen::Vector3d u = (c - origin_) / cell_size_;
  return Eigen::Vector3i(static_cast<int>(std::floor(u.x())), static_cast<int>(std::floor(u.y())),
                         static_cast<int>(std::floor(u.z())));
}

std::int64_t SpherePlacement::cell_key(const Eigen::Vector3i& cell) const {
  // Centres within largest_radius of the region's box, and their neighbours,
  // have cell indices from -2 to kCellsPerAxis - 1: 21 bits each keep them apart.
  const auto axis = [](int i) { return static_cast<std::int64_t>(i + 1) & (2 * kCellsPerAxis - 1); };
  return (axis(cell.x()) << 42) | (axis(cell.y()) << 21) | axis(cell.z());
}

Eigen::Vector3d SpherePlacement::random_centre(double r, std::mt19937_64& rng) const {
  if (region_.kind == FillRegion::Kind::Cylinder) {
    // Uniform over the disc of radius R - r: radius from sqrt of a uniform draw.
    const double rho = (region_.radius - r) * std::sqrt(uniform01(rng));
    const double phi = 2 * kPi * uniform01(rng);
    const double z = region_.bottom + r + (region_.top - region_.bottom - 2 * r) * uniform01(rng);
    return Eigen::Vector3d(region_.axis.x() + rho * std::cos(phi), region_.axis.y() + rho * std::sin(phi), z);
  }
  Eigen::Vector3d c;
  for (int a = 0; a < 3; ++a) c[a] = region_.lo[a] + r + (region_.hi[a] - region_.lo[a] - 2 * r) * uniform01(rng);
  return c;
}

bool SpherePlacement::free(const Eigen::Vector3d& c, double r) const {
  for (const auto& [centre, radius] : large_)
    if ((centre - c).squaredNorm() < (r + radius) * (r + radius)) return false;
  // A sphere within 2 largest_radius of c lies in c's cell or a neighbour.
  const Eigen::Vector3i home = cell_of(c);
  for (int dx = -1; dx <= 1; ++dx)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dz = -1; dz <= 1; ++dz) {
        const auto it = cells_.find(cell_key(home + Eigen::Vector3i(dx, dy, dz)));
        if (it == cells_.end()) continue;
        for (const std::size_t k : it->second) {
          const double reach = r + radii_[k];
          if ((centres_[k] - c).squaredNorm() < reach * reach) return false;
        }
      }
  return true;
}

void SpherePlacement::add_obstacle(const Eigen::Vector3d& centre, double r) {
  // Placed spheres lie inside the region's bounding box: an obstacle that
  // does not reach into it cannot meet one. One that does has its centre
  // within r of the box, so its cell is among the keyed ones.
  const Eigen::Vector3d nearest = centre.cwiseMax(region_.lo).cwiseMin(region_.hi);
  if ((nearest - centre).squaredNorm() >= r * r) return;
  if (r > largest_radius_) {
    large_.emplace_back(centre, r);
    return;
  }
  centres_.push_back(centre);
  radii_.push_back(r);
  cells_[cell_key(cell_of(centre))].push_back(centres_.size() - 1);
}

std::optional<Eigen::Vector3d> SpherePlacement::place(double r, std::mt19937_64& rng, int tries) {
  if (!(r > 0.0) || r > largest_radius_)
    throw std::invalid_argument("sphere placement: a radius must be positive and at most the largest radius");
  if (!region_.fits(r)) return std::nullopt;
  for (int t = 0; t < tries; ++t) {
    Eigen::Vector3d c = random_centre(r, rng);
    if (!region_.holds(c, r)) continue;  // round-off at the boundary
    if (!free(c, r)) continue;
    centres_.push_back(c);
    radii_.push_back(r);
    cells_[cell_key(cell_of(c))].push_back(centres_.size() - 1);
    return c;
  }
  return std::nullopt;
}

}  // namespace talus::core
