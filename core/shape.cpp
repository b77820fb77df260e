#include "core/shape.hpp"

#include "core/convex_hull.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace talus::core {
namespace {

void check_radius(double r, const char* who) {
  if (!(r >= 0.0) || !std::isfinite(r))
    throw std::invalid_argument(std::string(who) + ": sphero-radius must be finite and >= 0, got " +
                                std::to_string(r));
}

[[noreturn]] void invalid(const std::string& what) { throw std::invalid_argument("invalid shape: " + what); }

}  // namespace

Shape make_box_shape(double a, double b, double c, double sphero_radius) {
  if (!(a > 0.0 && b > 0.0 && c > 0.0) || !std::isfinite(a + b + c))
    throw std::invalid_argument("make_box_shape: edge lengths must be finite and > 0");
  check_radius(sphero_radius, "make_box_shape");
  std::vector<Eigen::Vector3d> vertices;
  for (int k = 0; k < 8; ++k)
    vertices.emplace_back((k & 1 ? 0.5 : -0.5) * a, (k & 2 ? 0.5 : -0.5) * b, (k & 4 ? 0.5 : -0.5) * c);
  // Vertex k has bit 0 = +x, bit 1 = +y, bit 2 = +z.
  const std::vector<std::vector<int>> loops = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                               {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  return make_polyhedron_shape(std::move(vertices), loops, sphero_radius);
}

double bounding_radius(const Shape& shape) {
  double r = 0.0;
  for (const auto& v : shape.vertices) r = std::max(r, v.norm());
  return r + shape.sphero_radius;
}

bool all_spheres(const std::vector<Shape>& shapes) {
  return std::all_of(shapes.begin(), shapes.end(), [](const Shape& s) { return s.is_sphere(); });
}

double default_skin(const std::vector<Shape>& shapes) {
  double largest = 0.0;
  for (const Shape& s : shapes) largest = std::max(largest, bounding_radius(s));
  return (all_spheres(shapes) ? 0.2 : 0.1) * largest;
}

int default_pairs_per_grain(const std::vector<Shape>& shapes) { return all_spheres(shapes) ? 8 : 16; }

Shape make_sphere_shape(double sphero_radius, const Eigen::Vector3d& centre) {
  if (!(sphero_radius > 0.0) || !std::isfinite(sphero_radius))
    throw std::invalid_argument("make_sphere_shape: radius must be finite and > 0");
  if (!centre.allFinite()) throw std::invalid_argument("make_sphere_shape: centre must be finite");
  Shape s;
  s.vertices.push_back(centre);
  s.sphero_radius = sphero_radius;
  return s;
}

Shape make_hull_shape(const std::vector<Eigen::Vector3d>& points, double sphero_radius) {
  check_radius(sphero_radius, "make_hull_shape");
  Polyhedron hull = convex_hull(points);
  return make_polyhedron_shape(std::move(hull.vertices), hull.loops, sphero_radius);
}

Shape make_voro_cell_shape(voro::voronoicell_neighbor& cell, const Eigen::Vector3d& particle, double sphero_radius) {
  check_radius(sphero_radius, "make_voro_cell_shape");
  Polyhedron poly = polyhedron_from_voro_cell(cell, particle);
  return make_polyhedron_shape(std::move(poly.vertices), poly.loops, sphero_radius);
}

Shape make_polyhedron_shape(std::vector<Eigen::Vector3d> vertices, const std::vector<std::vector<int>>& loops,
                            double sphero_radius) {
  check_radius(sphero_radius, "make_polyhedron_shape");
  const int nv = static_cast<int>(vertices.size());
  if (nv < 4 || loops.size() < 4)
    throw std::invalid_argument("make_polyhedron_shape: a polyhedron needs at least 4 vertices and 4 faces");
  // Keep only vertices that faces use, in first-use order.
  std::vector<int> remap(static_cast<std::size_t>(nv), -1);
  Shape s;
  s.sphero_radius = sphero_radius;
  for (std::size_t f = 0; f < loops.size(); ++f) {
    if (loops[f].size() < 3)
      throw std::invalid_argument("make_polyhedron_shape: face " + std::to_string(f) + " has fewer than 3 vertices");
    Face face;
    for (int v : loops[f]) {
      if (v < 0 || v >= nv)
        throw std::invalid_argument("make_polyhedron_shape: face " + std::to_string(f) + " has vertex index " +
                                    std::to_string(v) + " out of range");
      if (!vertices[v].allFinite()) throw std::invalid_argument("make_polyhedron_shape: non-finite vertex");
      if (remap[v] < 0) {
        remap[v] = static_cast<int>(s.vertices.size());
        s.vertices.push_back(vertices[v]);
      }
      face.loop.push_back(remap[v]);
    }
    s.faces.push_back(std::move(face));
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : s.vertices) mean += v;
  mean /= static_cast<double>(s.vertices.size());
  Eigen::Vector3d lo = s.vertices[0];
  Eigen::Vector3d hi = s.vertices[0];
  for (const auto& v : s.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double size = (hi - lo).norm();
  if (!(size > 0.0)) throw std::invalid_argument("make_polyhedron_shape: all vertices coincide");

  for (std::size_t f = 0; f < s.faces.size(); ++f) {
    Face& face = s.faces[f];
    const int n = static_cast<int>(face.loop.size());
    Eigen::Vector3d newell = Eigen::Vector3d::Zero();
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d a = s.vertices[face.loop[i]] - mean;
      const Eigen::Vector3d b = s.vertices[face.loop[(i + 1) % n]] - mean;
      newell += a.cross(b);
      centre += a;
    }
    centre /= n;
    const double twice_area = newell.norm();
    if (!(twice_area > 1e-24 * size * size))
      throw std::invalid_argument("make_polyhedron_shape: face " + std::to_string(f) + " has zero area");
    face.normal = newell / twice_area;
    if (face.normal.dot(centre) < 0.0) {
      std::reverse(face.loop.begin(), face.loop.end());
      face.normal = -face.normal;
    }
    face.offset = face.normal.dot(centre + mean);
  }

  for (const Face& face : s.faces) {
    const int n = static_cast<int>(face.loop.size());
    for (int i = 0; i < n; ++i) {
      const int a = face.loop[i];
      const int b = face.loop[(i + 1) % n];
      s.edges.push_back({std::min(a, b), std::max(a, b)});
    }
  }
  std::sort(s.edges.begin(), s.edges.end());
  s.edges.erase(std::unique(s.edges.begin(), s.edges.end()), s.edges.end());
  validate_shape(s);
  return s;
}

double core_diameter(const Shape& shape) {
  double best = 0.0;
  for (std::size_t i = 0; i < shape.vertices.size(); ++i)
    for (std::size_t j = i + 1; j < shape.vertices.size(); ++j)
      best = std::max(best, (shape.vertices[i] - shape.vertices[j]).norm());
  return best;
}

void validate_shape(const Shape& shape, double tolerance) {
  if (!(shape.sphero_radius >= 0.0) || !std::isfinite(shape.sphero_radius)) invalid("sphero-radius not finite/>= 0");
  for (const auto& v : shape.vertices)
    if (!v.allFinite()) invalid("non-finite vertex");
  if (shape.vertices.size() == 1) {
    if (!shape.edges.empty() || !shape.faces.empty()) invalid("a single-vertex core has no edges or faces");
    if (!(shape.sphero_radius > 0.0)) invalid("a sphere needs a sphero-radius > 0");
    return;
  }
  const int nv = static_cast<int>(shape.vertices.size());
  if (nv < 4 || shape.faces.size() < 4) invalid("a polyhedral core needs >= 4 vertices and >= 4 faces");
  // Size scale for the tolerance: the bounding-box diagonal (O(V)).
  Eigen::Vector3d lo = shape.vertices[0];
  Eigen::Vector3d hi = shape.vertices[0];
  for (const auto& v : shape.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double tol = tolerance * (hi - lo).norm();
  // Directed edges (a, b) of all loops, sorted: each must appear once, with
  // its reverse (two faces per edge, opposite orientation).
  auto key = [](int a, int b) { return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b); };
  std::vector<std::uint64_t> directed;
  for (std::size_t f = 0; f < shape.faces.size(); ++f) {
    const Face& face = shape.faces[f];
    auto tag = [f](const char* what) { return "face " + std::to_string(f) + ": " + what; };
    if (face.loop.size() < 3) invalid(tag("fewer than 3 vertices"));
    if (std::abs(face.normal.norm() - 1.0) > 1e-12) invalid(tag("normal is not unit"));
    const int n = static_cast<int>(face.loop.size());
    for (int i = 0; i < n; ++i)
      if (face.loop[i] < 0 || face.loop[i] >= nv) invalid(tag("vertex index out of range"));
    for (int i = 0; i < n; ++i) {
      const int a = face.loop[i];
      const int b = face.loop[(i + 1) % n];
      const int c = face.loop[(i + 2) % n];
      if (std::abs(face.normal.dot(shape.vertices[a]) - face.offset) > tol) invalid(tag("vertex off the face plane"));
      // Convex and counter-clockwise seen from outside: every turn is left
      // about the outward normal.
      const Eigen::Vector3d turn = (shape.vertices[b] - shape.vertices[a]).cross(shape.vertices[c] - shape.vertices[b]);
      if (turn.dot(face.normal) < -tol * tol) invalid(tag("loop not convex counter-clockwise seen from outside"));
      directed.push_back(key(a, b));
    }
    for (const auto& v : shape.vertices)
      if (face.normal.dot(v) - face.offset > tol) invalid(tag("a vertex lies outside the face plane (not convex)"));
  }
  std::sort(directed.begin(), directed.end());
  for (std::size_t i = 0; i < directed.size(); ++i) {
    if (i > 0 && directed[i] == directed[i - 1]) invalid("directed edge used twice (inconsistent orientation)");
    const std::uint64_t reverse = (directed[i] << 32) | (directed[i] >> 32);
    if (!std::binary_search(directed.begin(), directed.end(), reverse))
      invalid("edge bordered by only one face (core not closed)");
  }
  if (directed.size() != 2 * shape.edges.size()) invalid("edge list does not match the face loops");
  for (std::size_t i = 0; i < shape.edges.size(); ++i) {
    const auto& e = shape.edges[i];
    if (!(e[0] < e[1])) invalid("edge indices not ordered a < b");
    if (i > 0 && !(shape.edges[i - 1] < e)) invalid("edge list not sorted and unique");
    if (!std::binary_search(directed.begin(), directed.end(), key(e[0], e[1]))) invalid("edge not on any face");
  }
  const long euler = static_cast<long>(nv) - static_cast<long>(shape.edges.size()) +
                     static_cast<long>(shape.faces.size());
  if (euler != 2) invalid("Euler characteristic V - E + F = " + std::to_string(euler) + ", expected 2");
}

std::size_t shape_memory_bytes(const Shape& shape) {
  std::size_t bytes = sizeof(Shape) + shape.vertices.capacity() * sizeof(Eigen::Vector3d) +
                      shape.edges.capacity() * sizeof(std::array<int, 2>) + shape.faces.capacity() * sizeof(Face);
  for (const Face& f : shape.faces) bytes += f.loop.capacity() * sizeof(int);
  return bytes;
}

}  // namespace talus::core
