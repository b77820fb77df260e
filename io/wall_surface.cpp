#include "io/wall_surface.hpp"

#include <cmath>

#include <kernels/constants.hpp>

namespace talus::io {

namespace {

Vector3 add(const Vector3& a, const Vector3& b, double s = 1.0) {
  return {a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2]};
}
double dot(const Vector3& a, const Vector3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vector3 cross(const Vector3& a, const Vector3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vector3 unit(const Vector3& a) {
  const double n = std::sqrt(dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}

// Two unit vectors that make a right-handed frame with the unit n.
void frame_of(const Vector3& n, Vector3& u, Vector3& v) {
  const Vector3 other = std::abs(n[0]) < 0.9 ? Vector3{1, 0, 0} : Vector3{0, 1, 0};
  u = unit(cross(n, other));
  v = cross(n, u);
}

std::int64_t add_point(SurfaceMesh& mesh, const Vector3& p) {
  mesh.points.insert(mesh.points.end(), p.begin(), p.end());
  return static_cast<std::int64_t>(mesh.points.size() / 3 - 1);
}

void add_triangle(SurfaceMesh& mesh, std::int64_t a, std::int64_t b, std::int64_t c, std::int64_t index) {
  mesh.triangles.insert(mesh.triangles.end(), {a, b, c});
  mesh.grain.push_back(index);
}

}  // namespace

void append_wall_surface(const Wall& wall, const Vector3& point, const Vector3& direction, const Vector3& lo,
                         const Vector3& hi, std::int64_t index, SurfaceMesh& mesh, const Quaternion& turn) {
  if (wall.type == WallType::Mesh) {
    // Its own triangles, placed, turned about its point and carried with it.
    const std::int64_t first = static_cast<std::int64_t>(mesh.points.size() / 3);
    const Vector3 q{turn[1], turn[2], turn[3]};
    for (const Vector3& v : wall.vertices) {
      const Vector3 p = wall.placed_vertex(v);
      const Vector3 d{p[0] - wall.point[0], p[1] - wall.point[1], p[2] - wall.point[2]};
      // d turned by the unit quaternion: d + 2 w (q x d) + 2 q x (q x d).
      const Vector3 c = cross(q, d);
      const Vector3 turned = add(add(d, c, 2.0 * turn[0]), cross(q, c), 2.0);
      add_point(mesh, add(point, turned));
    }
    for (const Vector3& t : wall.triangles)
      add_triangle(mesh, first + static_cast<std::int64_t>(t[0]), first + static_cast<std::int64_t>(t[1]),
                   first + static_cast<std::int64_t>(t[2]), index);
    return;
  }
  const Vector3 centre{0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  const Vector3 span{hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
  const double diagonal = std::sqrt(dot(span, span));
  const Vector3 n = unit(direction);
  Vector3 u, v;
  frame_of(n, u, v);
  if (wall.type == WallType::Plane) {
    const Vector3 foot = add(centre, n, -dot(add(centre, point, -1.0), n));
    const double h = 0.5 * diagonal;
    const std::int64_t a = add_point(mesh, add(add(foot, u, -h), v, -h)), b = add_point(mesh, add(add(foot, u, h), v, -h)),
                       c = add_point(mesh, add(add(foot, u, h), v, h)), d = add_point(mesh, add(add(foot, u, -h), v, h));
    add_triangle(mesh, a, b, c, index);
    add_triangle(mesh, a, c, d, index);
    return;
  }
  // Cylinder: from `start` along n over `length`.
  Vector3 start = point;
  double length = wall.length;
  if (!(length > 0)) {
    length = diagonal;
    start = add(point, n, dot(add(centre, point, -1.0), n) - 0.5 * diagonal);
  }
  constexpr int kFacets = 48;
  const std::int64_t first = static_cast<std::int64_t>(mesh.points.size() / 3);
  for (int k = 0; k < kFacets; ++k) {
    const double phi = 2.0 * kPi * k / kFacets;
    const Vector3 radial = add(Vector3{u[0] * std::cos(phi), u[1] * std::cos(phi), u[2] * std::cos(phi)}, v,
                               std::sin(phi));
    const Vector3 bottom = add(start, radial, wall.radius);
    add_point(mesh, bottom);
    add_point(mesh, add(bottom, n, length));
  }
  for (int k = 0; k < kFacets; ++k) {
    const std::int64_t a = first + 2 * k, b = first + 2 * ((k + 1) % kFacets);
    add_triangle(mesh, a, b, b + 1, index);
    add_triangle(mesh, a, b + 1, a + 1, index);
  }
}

}  // namespace talus::io
