#include "io/scene.hpp"

#include <kernels/restitution.hpp>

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

double Wall::distance(const Vector3& p) const {
  const Vector3 d{p[0] - point[0], p[1] - point[1], p[2] - point[2]};
  if (type == WallType::Plane) return d[0] * normal[0] + d[1] * normal[1] + d[2] * normal[2];
  if (type == WallType::Mesh) return std::numeric_limits<double>::infinity();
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
  return false;
}

}  // namespace talus::io
