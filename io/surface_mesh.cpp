#include "io/surface_mesh.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

namespace talus::io {

void append_grain_surface(const core::Shape& shape, const Vector3& position, const Quaternion& orientation,
                          std::int64_t grain_index, SurfaceMesh& mesh) {
  if (shape.faces.empty()) return;
  const Eigen::Quaterniond q(orientation[0], orientation[1], orientation[2], orientation[3]);
  const Eigen::Vector3d x0(position[0], position[1], position[2]);
  const double r = shape.sphero_radius;

  // One point per (face, corner): the corner moved out by r along the face normal.
  std::map<std::pair<int, int>, std::int64_t> corner_point;  // (face, vertex) -> point index
  auto add_point = [&](const Eigen::Vector3d& body) {
    const Eigen::Vector3d world = x0 + q * body;
    mesh.points.insert(mesh.points.end(), {world.x(), world.y(), world.z()});
    return static_cast<std::int64_t>(mesh.points.size() / 3 - 1);
  };
  auto point = [&](std::int64_t i) {
    return Eigen::Vector3d(mesh.points[3 * i], mesh.points[3 * i + 1], mesh.points[3 * i + 2]);
  };
  // Counter-clockwise seen from outside: `outward` (body frame) says which side that is.
  auto add_triangle = [&](std::int64_t a, std::int64_t b, std::int64_t c, const Eigen::Vector3d& outward) {
    const Eigen::Vector3d normal = (point(b) - point(a)).cross(point(c) - point(a));
    if (normal.dot(q * outward) < 0) std::swap(b, c);
    mesh.triangles.insert(mesh.triangles.end(), {a, b, c});
    mesh.grain.push_back(grain_index);
  };
  std::vector<std::vector<int>> faces_of_vertex(shape.vertices.size());
  for (int f = 0; f < static_cast<int>(shape.faces.size()); ++f) {
    const core::Face& face = shape.faces[static_cast<std::size_t>(f)];
    for (int v : face.loop) {
      corner_point[{f, v}] = add_point(shape.vertices[static_cast<std::size_t>(v)] + r * face.normal);
      faces_of_vertex[static_cast<std::size_t>(v)].push_back(f);
    }
    for (std::size_t k = 1; k + 1 < face.loop.size(); ++k)
      add_triangle(corner_point[{f, face.loop[0]}], corner_point[{f, face.loop[k]}], corner_point[{f, face.loop[k + 1]}],
                   face.normal);
  }
  if (r <= 0.0) return;
  // Edge chords: the quad between the two faces that share the edge.
  for (const auto& edge : shape.edges) {
    std::vector<int> shared;
    for (int f : faces_of_vertex[static_cast<std::size_t>(edge[0])])
      if (std::find(faces_of_vertex[static_cast<std::size_t>(edge[1])].begin(),
                    faces_of_vertex[static_cast<std::size_t>(edge[1])].end(), f) !=
          faces_of_vertex[static_cast<std::size_t>(edge[1])].end())
        shared.push_back(f);
    if (shared.size() != 2) continue;
    const std::int64_t a0 = corner_point[{shared[0], edge[0]}], b0 = corner_point[{shared[0], edge[1]}];
    const std::int64_t a1 = corner_point[{shared[1], edge[0]}], b1 = corner_point[{shared[1], edge[1]}];
    const Eigen::Vector3d outward =
        shape.faces[static_cast<std::size_t>(shared[0])].normal + shape.faces[static_cast<std::size_t>(shared[1])].normal;
    add_triangle(a0, b0, b1, outward);
    add_triangle(a0, b1, a1, outward);
  }
  // Vertex fans: the moved corners around the vertex, in angular order about their mean normal.
  for (std::size_t v = 0; v < shape.vertices.size(); ++v) {
    const auto& faces = faces_of_vertex[v];
    if (faces.size() < 3) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int f : faces) mean += shape.faces[static_cast<std::size_t>(f)].normal;
    mean.normalize();
    const Eigen::Vector3d u = mean.unitOrthogonal(), w = mean.cross(u);
    std::vector<std::pair<double, int>> around;
    for (int f : faces) {
      const Eigen::Vector3d& n = shape.faces[static_cast<std::size_t>(f)].normal;
      around.emplace_back(std::atan2(n.dot(w), n.dot(u)), f);
    }
    std::sort(around.begin(), around.end());
    const std::int64_t centre = add_point(shape.vertices[v] + r * mean);
    for (std::size_t k = 0; k < around.size(); ++k)
      add_triangle(centre, corner_point[{around[k].second, static_cast<int>(v)}],
                   corner_point[{around[(k + 1) % around.size()].second, static_cast<int>(v)}], mean);
  }
}

}  // namespace talus::io
