#include "core/cross_section.hpp"

#include <kernels/constants.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace talus::core {
namespace {


double wrap_angle(double a) {
  a = std::fmod(a, 2.0 * kPi);
  if (a < 0.0) a += 2.0 * kPi;
  if (a >= 2.0 * kPi) a = 0.0;
  return a;
}

void require_positive(double v, const char* what) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string("CrossSection: ") + what + " must be finite and > 0");
}

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

}  // namespace

CrossSection::CrossSection(Kind kind, std::vector<Eigen::Vector2d> vertices)
    : kind_(kind), vertices_(std::move(vertices)) {
  const int n = static_cast<int>(vertices_.size());
  if (n < 3) throw std::invalid_argument("CrossSection: a polygon needs at least 3 vertices");
  double scale = 0.0;
  for (const auto& v : vertices_) {
    if (!v.allFinite()) throw std::invalid_argument("CrossSection: non-finite vertex");
    scale = std::max(scale, v.norm());
  }
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d e1 = vertices_[(k + 1) % n] - vertices_[k];
    const Eigen::Vector2d e2 = vertices_[(k + 2) % n] - vertices_[(k + 1) % n];
    if (!(e1.norm() > 1e-12 * scale))
      throw std::invalid_argument("CrossSection: repeated vertex " + std::to_string(k));
    if (!(cross2(e1, e2) > 1e-12 * e1.norm() * e2.norm()))
      throw std::invalid_argument(
          "CrossSection: polygon must be strictly convex and counter-clockwise (turn at vertex " +
          std::to_string((k + 1) % n) + " is not a left turn)");
  }
  // Strict convexity per turn plus total turning 2 pi rules out self-overlap.
  if (!(area() > 0.0)) throw std::invalid_argument("CrossSection: polygon has no area");
}

CrossSection CrossSection::square(double side) {
  require_positive(side, "square side");
  const double h = 0.5 * side;
  return CrossSection(Kind::Square, {{-h, -h}, {h, -h}, {h, h}, {-h, h}});
}

CrossSection CrossSection::triangle(double side) {
  require_positive(side, "triangle side");
  const double circumradius = side / std::sqrt(3.0);
  std::vector<Eigen::Vector2d> v;
  for (int k = 0; k < 3; ++k) {
    const double a = kPi / 2.0 + 2.0 * kPi * k / 3.0;
    v.emplace_back(circumradius * std::cos(a), circumradius * std::sin(a));
  }
  return CrossSection(Kind::Triangle, std::move(v));
}

CrossSection CrossSection::rectangle(double length_x, double width_y) {
  require_positive(length_x, "rectangle length");
  require_positive(width_y, "rectangle width");
  const double hx = 0.5 * length_x;
  const double hy = 0.5 * width_y;
  return CrossSection(Kind::Rectangle, {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}});
}

CrossSection CrossSection::circle(double radius, int segments) {
  require_positive(radius, "circle radius");
  if (segments < 3) throw std::invalid_argument("CrossSection: a circle needs at least 3 segments");
  std::vector<Eigen::Vector2d> v;
  for (int k = 0; k < segments; ++k) {
    const double a = 2.0 * kPi * k / segments;
    v.emplace_back(radius * std::cos(a), radius * std::sin(a));
  }
  return CrossSection(Kind::Circle, std::move(v));
}

CrossSection CrossSection::polygon(std::vector<Eigen::Vector2d> vertices) {
  return CrossSection(Kind::Polygon, std::move(vertices));
}

int circle_segments(double radius, double grain_size) {
  require_positive(radius, "circle radius");
  require_positive(grain_size, "grain size");
  const double ratio = std::min(1.0, 0.01 * grain_size / radius);
  const double n = kPi / std::acos(1.0 - ratio);
  return std::max(8, static_cast<int>(std::ceil(n)));
}

double CrossSection::area() const {
  double twice = 0.0;
  const std::size_t n = vertices_.size();
  for (std::size_t k = 0; k < n; ++k) twice += cross2(vertices_[k], vertices_[(k + 1) % n]);
  return 0.5 * twice;
}

Eigen::Vector2d CrossSection::centroid() const {
  // Relative to vertex 0 for round-off.
  const Eigen::Vector2d o = vertices_[0];
  double twice = 0.0;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (std::size_t k = 1; k + 1 < vertices_.size(); ++k) {
    const Eigen::Vector2d a = vertices_[k] - o;
    const Eigen::Vector2d b = vertices_[k + 1] - o;
    const double t = cross2(a, b);
    twice += t;
    sum += t * (a + b) / 3.0;
  }
  return o + sum / twice;
}

double CrossSection::equivalent_radius() const { return std::sqrt(area() / kPi); }

Eigen::Vector2d CrossSection::edge_normal(int k) const {
  const int n = static_cast<int>(vertices_.size());
  if (k < 0 || k >= n) throw std::out_of_range("CrossSection::edge_normal: edge index out of range");
  const Eigen::Vector2d e = vertices_[(k + 1) % n] - vertices_[k];
  return Eigen::Vector2d(e.y(), -e.x()).normalized();
}

double CrossSection::edge_offset(int k) const { return edge_normal(k).dot(vertices_[k]); }

bool CrossSection::contains(const Eigen::Vector2d& p) const {
  for (int k = 0; k < static_cast<int>(vertices_.size()); ++k)
    if (edge_normal(k).dot(p) > edge_offset(k)) return false;
  return true;
}

double CrossSection::radius_along(double theta) const {
  const Eigen::Vector2d u(std::cos(theta), std::sin(theta));
  const Eigen::Vector2d c = centroid();
  double best = INFINITY;
  for (int k = 0; k < static_cast<int>(vertices_.size()); ++k) {
    const Eigen::Vector2d nk = edge_normal(k);
    const double along = nk.dot(u);
    if (along > 0.0) best = std::min(best, (edge_offset(k) - nk.dot(c)) / along);
  }
  return best;
}

std::vector<double> CrossSection::edge_directions() const {
  std::vector<double> out;
  if (kind_ == Kind::Circle) return out;
  for (int k = 0; k < static_cast<int>(vertices_.size()); ++k) {
    const Eigen::Vector2d nk = edge_normal(k);
    out.push_back(wrap_angle(std::atan2(nk.y(), nk.x())));
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<double> CrossSection::vertex_directions() const {
  std::vector<double> out;
  if (kind_ == Kind::Circle) return out;
  const Eigen::Vector2d c = centroid();
  for (const auto& v : vertices_) out.push_back(wrap_angle(std::atan2(v.y() - c.y(), v.x() - c.x())));
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<double> CrossSection::long_edge_directions() const {
  if (kind_ != Kind::Rectangle) throw std::logic_error("long_edge_directions: only for rectangles");
  const double lx = vertices_[1].x() - vertices_[0].x();
  const double ly = vertices_[2].y() - vertices_[1].y();
  return lx >= ly ? std::vector<double>{0.0, kPi} : std::vector<double>{kPi / 2.0, 3.0 * kPi / 2.0};
}

std::vector<double> CrossSection::short_edge_directions() const {
  if (kind_ != Kind::Rectangle) throw std::logic_error("short_edge_directions: only for rectangles");
  const double lx = vertices_[1].x() - vertices_[0].x();
  const double ly = vertices_[2].y() - vertices_[1].y();
  return lx >= ly ? std::vector<double>{kPi / 2.0, 3.0 * kPi / 2.0} : std::vector<double>{0.0, kPi};
}

std::string CrossSection::describe() const {
  static const char* names[] = {"square", "triangle", "rectangle", "circle", "polygon"};
  std::ostringstream s;
  s << names[static_cast<int>(kind_)] << " (" << vertices_.size() << " vertices, area " << area() << " m^2)";
  return s.str();
}

}  // namespace talus::core
