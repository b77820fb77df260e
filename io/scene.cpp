#include "io/scene.hpp"

#include <kernels/restitution.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace talus::io {

std::size_t Scene::material_index(const std::string& name) const {
  for (std::size_t i = 0; i < materials.size(); ++i)
    if (materials[i].name == name) return i;
  throw std::out_of_range("no material called '" + name + "' in scene " + source);
}

const NamedShape& Scene::shape_named(const std::string& name) const {
  for (const NamedShape& shape : shapes)
    if (shape.name == name) return shape;
  throw std::out_of_range("no shape called '" + name + "' in scene " + source);
}

double damping_ratio_of(const Material& material) {
  if (material.damping_ratio) return *material.damping_ratio;
  return ::talus::damping_ratio_from_restitution(material.restitution.value_or(1.0));
}

const char* to_string(EndCondition value) {
  switch (value) {
    case EndCondition::Duration: return "duration";
    case EndCondition::Rest: return "rest";
  }
  return "?";
}

const char* to_string(CrossSection value) {
  switch (value) {
    case CrossSection::Square: return "square";
    case CrossSection::Triangle: return "triangle";
    case CrossSection::Rectangle: return "rectangle";
    case CrossSection::Circle: return "circle";
    case CrossSection::Polygon: return "polygon";
  }
  return "?";
}

const char* to_string(GeneratorType value) {
  switch (value) {
    case GeneratorType::Column: return "column";
    case GeneratorType::SphereBed: return "sphere_bed";
    case GeneratorType::Fill: return "fill";
  }
  return "?";
}

const char* to_string(GrainShapeKind value) {
  switch (value) {
    case GrainShapeKind::Sphere: return "sphere";
    case GrainShapeKind::Box: return "box";
    case GrainShapeKind::Polyhedron: return "polyhedron";
    case GrainShapeKind::Named: return "named";
  }
  return "?";
}

const char* to_string(SurfaceFrames value) {
  switch (value) {
    case SurfaceFrames::None: return "none";
    case SurfaceFrames::FirstAndLast: return "first_and_last";
    case SurfaceFrames::Every: return "every_frame";
  }
  return "?";
}

std::string Scene::place_of(const std::string& key_path) const {
  const auto it = key_places.find(key_path);
  return it == key_places.end() ? source : it->second;
}

const std::vector<std::string>& known_frame_fields() {
  static const std::vector<std::string> fields{"position", "quaternion", "velocity", "angular_velocity"};
  return fields;
}

std::vector<std::string> accepted_frame_fields() {
  std::vector<std::string> fields = known_frame_fields();
  fields.push_back(kContactForcesField);
  return fields;
}

namespace {

Vector3 sub(const Vector3& a, const Vector3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot3(const Vector3& a, const Vector3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Distance from p to the closed triangle a b c (Ericson, Real-Time Collision
// Detection, 5.1.5: the Voronoi region of p, then its closest point).
double point_triangle_distance(const Vector3& p, const Vector3& a, const Vector3& b, const Vector3& c) {
  const Vector3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const auto at = [&](double v, double w) {
    const Vector3 q{a[0] + v * ab[0] + w * ac[0], a[1] + v * ab[1] + w * ac[1], a[2] + v * ab[2] + w * ac[2]};
    const Vector3 d = sub(p, q);
    return std::sqrt(dot3(d, d));
  };
  const double d1 = dot3(ab, ap), d2 = dot3(ac, ap);
  if (d1 <= 0 && d2 <= 0) return at(0, 0);
  const Vector3 bp = sub(p, b);
  const double d3 = dot3(ab, bp), d4 = dot3(ac, bp);
  if (d3 >= 0 && d4 <= d3) return at(1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return at(d1 / (d1 - d3), 0);
  const Vector3 cp = sub(p, c);
  const double d5 = dot3(ab, cp), d6 = dot3(ac, cp);
  if (d6 >= 0 && d5 <= d6) return at(0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return at(0, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return at(1 - w, w);
  }
  const double denom = 1 / (va + vb + vc);
  return at(vb * denom, vc * denom);
}

}  // namespace

Vector3 Wall::placed_vertex(const Vector3& v) const {
  const Quaternion& q = orientation;
  const double x = scale * v[0], y = scale * v[1], z = scale * v[2];
  // t = 2 (q_v x p); p' = p + w t + q_v x t
  const double tx = 2 * (q[2] * z - q[3] * y), ty = 2 * (q[3] * x - q[1] * z), tz = 2 * (q[1] * y - q[2] * x);
  return {point[0] + x + q[0] * tx + (q[2] * tz - q[3] * ty), point[1] + y + q[0] * ty + (q[3] * tx - q[1] * tz),
          point[2] + z + q[0] * tz + (q[1] * ty - q[2] * tx)};
}

double Wall::distance(const Vector3& p) const {
  const Vector3 d{p[0] - point[0], p[1] - point[1], p[2] - point[2]};
  if (type == WallType::Plane) return d[0] * normal[0] + d[1] * normal[1] + d[2] * normal[2];
  if (type == WallType::Mesh) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const Vector3& t : triangles) {
      const std::size_t i = static_cast<std::size_t>(t[0]), j = static_cast<std::size_t>(t[1]),
                        k = static_cast<std::size_t>(t[2]);
      if (i >= vertices.size() || j >= vertices.size() || k >= vertices.size()) continue;  // refused elsewhere
      nearest = std::min(nearest, point_triangle_distance(p, placed_vertex(vertices[i]), placed_vertex(vertices[j]),
                                                          placed_vertex(vertices[k])));
    }
    return nearest - sphero_radius;
  }
  const double s = d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2];
  const double rx = d[0] - s * axis[0], ry = d[1] - s * axis[1], rz = d[2] - s * axis[2];
  const double rho = std::sqrt(rx * rx + ry * ry + rz * rz);
  return inside ? radius - rho : rho - radius;
}

bool OutputSettings::records_wall_loads(const std::vector<Wall>& walls) const {
  return wall_loads ? *wall_loads && !walls.empty() : any_wall_moves(walls);
}

bool any_wall_moves(const std::vector<Wall>& walls) {
  for (const Wall& w : walls)
    if (w.moves()) return true;
  return false;
}

bool Wall::moves() const {
  for (int a = 0; a < 3; ++a)
    if (velocity[a] != 0.0 || angular_velocity[a] != 0.0) return true;
  for (const auto* list : {&schedule_velocity, &schedule_angular_velocity})
    if (*list)
      for (const Vector3& v : **list)
        if (v[0] != 0.0 || v[1] != 0.0 || v[2] != 0.0) return true;
  return false;
}

}  // namespace talus::io
