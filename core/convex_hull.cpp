#include "core/convex_hull.hpp"

#include <voro++/voro++.hh>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace talus::core {
namespace {

// Reads a computed voro++ cell (coordinates relative to its origin) into a
// Polyhedron mapped back by x = origin + scale * y. Loops are made
// counter-clockwise seen from outside (voro++'s own order is checked, not
// assumed).
Polyhedron read_cell(voro::voronoicell_neighbor& cell, const Eigen::Vector3d& origin, double scale) {
  std::vector<double> xyz;
  std::vector<int> face_vertices;
  std::vector<int> neighbours;
  cell.vertices(xyz);
  cell.face_vertices(face_vertices);
  cell.neighbors(neighbours);

  Polyhedron poly;
  poly.vertices.reserve(xyz.size() / 3);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) {
    poly.vertices.emplace_back(xyz[i], xyz[i + 1], xyz[i + 2]);
    mean += poly.vertices.back();
  }
  mean /= static_cast<double>(poly.vertices.size());

  std::size_t k = 0;
  std::size_t face = 0;
  while (k < face_vertices.size()) {
    const int n = face_vertices[k++];
    std::vector<int> loop(face_vertices.begin() + static_cast<std::ptrdiff_t>(k),
                          face_vertices.begin() + static_cast<std::ptrdiff_t>(k + n));
    k += static_cast<std::size_t>(n);
    // Newell normal: robust for a planar loop of any shape.
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d& a = poly.vertices[loop[i]];
      const Eigen::Vector3d& b = poly.vertices[loop[(i + 1) % n]];
      normal += a.cross(b);
      centre += a;
    }
    centre /= n;
    if (normal.dot(centre - mean) < 0.0) std::reverse(loop.begin(), loop.end());
    poly.loops.push_back(std::move(loop));
    const int id = face < neighbours.size() ? neighbours[face] : -1;
    poly.face_plane.push_back(id >= 0 ? id : -1);
    ++face;
  }
  for (auto& v : poly.vertices) v = origin + scale * v;
  return poly;
}

}  // namespace

Polyhedron polyhedron_from_voro_cell(voro::voronoicell_neighbor& cell, const Eigen::Vector3d& particle) {
  Polyhedron poly = read_cell(cell, particle, 1.0);
  std::fill(poly.face_plane.begin(), poly.face_plane.end(), -1);
  return poly;
}

std::optional<Polyhedron> intersect_halfspaces(const std::vector<HalfSpace>& halfspaces,
                                               const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max) {
  if (!(box_max.array() > box_min.array()).all())
    throw std::invalid_argument("intersect_halfspaces: box_max must exceed box_min on every axis");
  const Eigen::Vector3d origin = 0.5 * (box_min + box_max);
  const Eigen::Vector3d half = 0.5 * (box_max - box_min);
  const double scale = half.maxCoeff();
  voro::voronoicell_neighbor cell;
  cell.init(-half.x() / scale, half.x() / scale, -half.y() / scale, half.y() / scale, -half.z() / scale,
            half.z() / scale);
  for (std::size_t i = 0; i < halfspaces.size(); ++i) {
    const double length = halfspaces[i].normal.norm();
    if (!(length > 0.0) || !std::isfinite(length) || !std::isfinite(halfspaces[i].offset))
      throw std::invalid_argument("intersect_halfspaces: half-space " + std::to_string(i) +
                                  " has a zero or non-finite normal or offset");
    const Eigen::Vector3d n = halfspaces[i].normal / length;
    const double offset = (halfspaces[i].offset - halfspaces[i].normal.dot(origin)) / (length * scale);
    // voro++ keeps the side p . n < rsq / 2 of the plane.
    if (!cell.nplane(n.x(), n.y(), n.z(), 2.0 * offset, static_cast<int>(i))) return std::nullopt;
  }
  return read_cell(cell, origin, scale);
}

Polyhedron convex_hull(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4)
    throw std::invalid_argument("convex_hull: need at least 4 points, got " + std::to_string(points.size()));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) {
    if (!p.allFinite()) throw std::invalid_argument("convex_hull: a point is not finite");
    mean += p;
  }
  mean /= static_cast<double>(points.size());
  double scale = 0.0;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    scale = std::max(scale, (p - mean).norm());
    scatter += (p - mean) * (p - mean).transpose();
  }
  if (!(scale > 0.0)) throw std::invalid_argument("convex_hull: all points coincide");
  // Thinnest extent of the cloud: the smallest principal spread.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(scatter / static_cast<double>(points.size()));
  const double thinnest = std::sqrt(std::max(0.0, pca.eigenvalues()(0)));
  if (thinnest < 1e-9 * scale)
    throw std::invalid_argument(
        "convex_hull: points are coplanar or collinear (no volume); use a sphere for a single point or "
        "give points spanning three dimensions");

  std::vector<HalfSpace> dual_planes;
  dual_planes.reserve(points.size());
  for (const auto& p : points) dual_planes.push_back({(p - mean) / scale, 1.0});
  // The dual lies within 1/h of the origin, h the distance from the mean to the
  // nearest hull face; grow the bounding box until no box face remains.
  std::optional<Polyhedron> dual;
  for (double bound = 1e3; bound <= 1e12; bound *= 1e3) {
    dual = intersect_halfspaces(dual_planes, Eigen::Vector3d::Constant(-bound), Eigen::Vector3d::Constant(bound));
    if (dual && std::none_of(dual->face_plane.begin(), dual->face_plane.end(), [](int id) { return id < 0; }))
      break;
    dual.reset();
  }
  if (!dual) throw std::invalid_argument("convex_hull: the point set is too thin to build a hull");

  std::vector<HalfSpace> hull_planes;
  hull_planes.reserve(dual->vertices.size());
  for (const auto& v : dual->vertices) hull_planes.push_back({v, 1.0});
  auto hull = intersect_halfspaces(hull_planes, Eigen::Vector3d::Constant(-1.5), Eigen::Vector3d::Constant(1.5));
  if (!hull) throw std::logic_error("convex_hull: empty hull from a non-degenerate point set");
  // Back to world coordinates, snapping each hull vertex to its input point.
  for (auto& v : hull->vertices) {
    const Eigen::Vector3d world = mean + scale * v;
    double best = 1e-9 * scale;
    Eigen::Vector3d snapped = world;
    for (const auto& p : points) {
      const double dist = (p - world).norm();
      if (dist < best) {
        best = dist;
        snapped = p;
      }
    }
    v = snapped;
  }
  std::fill(hull->face_plane.begin(), hull->face_plane.end(), -1);
  return *hull;
}

}  // namespace talus::core
