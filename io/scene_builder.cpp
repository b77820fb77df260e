#include "io/scene_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>

#include <unistd.h>

#include "core/cross_section.hpp"
#include "core/mass_properties.hpp"
#include "core/voronoi_packing.hpp"
#include "io/scene_parser.hpp"
#include "io/scene_schema.hpp"
#include <kernels/constants.hpp>

namespace talus::io {

namespace {

Vector3 to_array(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

std::string short_length(double metres) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g m", metres);
  return buffer;
}

Quaternion to_array(const Eigen::Quaterniond& q) { return {q.w(), q.x(), q.y(), q.z()}; }
Eigen::Quaterniond to_eigen(const Quaternion& q) { return Eigen::Quaterniond(q[0], q[1], q[2], q[3]); }

core::CrossSection cross_section_of(const ColumnGenerator& g) {
  switch (g.cross_section) {
    case CrossSection::Square: return core::CrossSection::square(g.side);
    case CrossSection::Triangle: return core::CrossSection::triangle(g.side);
    case CrossSection::Rectangle: return core::CrossSection::rectangle(g.length, g.width);
    case CrossSection::Circle: return core::CrossSection::circle(g.radius, core::circle_segments(g.radius, g.cell_size));
    case CrossSection::Polygon: {
      std::vector<Eigen::Vector2d> vertices;
      for (const auto& v : g.vertices) vertices.emplace_back(v[0], v[1]);
      // Centred on its centroid, so `center` is the column axis for every kind.
      const Eigen::Vector2d centroid = core::CrossSection::polygon(vertices).centroid();
      for (auto& v : vertices) v -= centroid;
      return core::CrossSection::polygon(vertices);
    }
  }
  throw std::logic_error("unknown cross-section");
}

// One grain from a shape in any frame placed by (position, orientation).
BuiltGrain place(BuiltScene& built, const core::Shape& shape, const Eigen::Vector3d& position,
                 const Eigen::Quaterniond& orientation, double density) {
  const core::BodyFrameShape body = core::to_body_frame(shape);
  BuiltGrain g;
  g.shape = static_cast<int>(built.shapes.size());
  built.shapes.push_back(body.shape);
  g.position = to_array(position + orientation * body.position);
  g.orientation = to_array((orientation * body.orientation).normalized());
  g.volume = body.mass.volume;
  g.mass = density * body.mass.volume;
  g.principal_inertia = to_array(density * body.mass.principal_moments);
  g.bounding_radius = core::bounding_radius(body.shape);
  return g;
}

void add_explicit_grain(const Scene& scene, std::size_t index, BuiltScene& built) {
  const ExplicitGrain& e = scene.grains[index];
  const Material& material = scene.materials[scene.material_index(e.material)];
  const Eigen::Vector3d position(e.position[0], e.position[1], e.position[2]);
  const Eigen::Quaterniond orientation = to_eigen(e.orientation);
  BuiltGrain g;
  try {
    switch (e.shape) {
      case GrainShapeKind::Sphere: {
        // Spheres of one radius share a shape; mass properties in closed form.
        g.shape = -1;
        for (std::size_t s = 0; s < built.shapes.size(); ++s)
          if (built.shapes[s].is_sphere() && built.shapes[s].sphero_radius == e.radius) g.shape = static_cast<int>(s);
        if (g.shape < 0) {
          g.shape = static_cast<int>(built.shapes.size());
          built.shapes.push_back(core::make_sphere_shape(e.radius));
        }
        g.position = e.position;
        g.orientation = e.orientation;
        g.volume = 4.0 / 3.0 * kPi * e.radius * e.radius * e.radius;
        g.mass = material.density * g.volume;
        const double inertia = 0.4 * g.mass * e.radius * e.radius;
        g.principal_inertia = {inertia, inertia, inertia};
        g.bounding_radius = e.radius;
        break;
      }
      case GrainShapeKind::Box: {
        const double r = e.sphero_radius;
        g = place(built, core::make_box_shape(e.size[0] - 2 * r, e.size[1] - 2 * r, e.size[2] - 2 * r, r), position,
                  orientation, material.density);
        break;
      }
      case GrainShapeKind::Polyhedron: {
        std::vector<Eigen::Vector3d> points;
        for (const auto& v : e.vertices) points.emplace_back(v[0], v[1], v[2]);
        g = place(built, core::make_hull_shape(points, e.sphero_radius), position, orientation, material.density);
        break;
      }
    }
  } catch (const std::invalid_argument& error) {
    throw SceneError({scene.source + ": grains[" + std::to_string(index) + "]: cannot make the shape: " + error.what()});
  }
  g.velocity = e.velocity;
  g.angular_velocity = e.angular_velocity;
  g.material = static_cast<int>(scene.material_index(e.material));
  g.generator = -1;
  built.grains.push_back(g);
}

void add_column(const Scene& scene, std::size_t index, BuiltScene& built) {
  const ColumnGenerator& c = scene.generators[index];
  const Material& material = scene.materials[scene.material_index(c.material)];
  core::PackingParams params;
  core::Packing packing;
  try {
    params.section = cross_section_of(c);
    params.height = c.height;
    params.cell_size = c.cell_size;
    params.sphero_ratio = c.sphero_radius / c.cell_size;
    params.removal_fraction = c.removal_fraction;
    params.seed = static_cast<std::uint64_t>(c.seed);
    packing = core::generate_voronoi_packing(params);
  } catch (const std::invalid_argument& error) {
    throw SceneError(
        {scene.source + ": generators[" + std::to_string(index) + "] (" + c.name + "): cannot build the column: " +
         error.what()});
  }
  if (packing.grains.empty())
    throw SceneError({scene.source + ": generators[" + std::to_string(index) + "] (" + c.name +
                      "): the column gives no grain (every cell was rejected or removed)"});
  const Eigen::Vector3d shift(c.center[0], c.center[1], c.base_z);
  for (const core::Grain& grain : packing.grains) {
    BuiltGrain g;
    g.shape = static_cast<int>(built.shapes.size());
    built.shapes.push_back(grain.shape);
    g.position = to_array(grain.position + shift);
    g.orientation = to_array(grain.orientation.normalized());
    g.volume = grain.mass.volume;
    g.mass = material.density * grain.mass.volume;
    g.principal_inertia = to_array(material.density * grain.mass.principal_moments);
    g.bounding_radius = core::bounding_radius(grain.shape);
    g.material = static_cast<int>(scene.material_index(c.material));
    g.generator = static_cast<int>(index);
    built.grains.push_back(g);
  }
  built.generators.push_back({c.name, core::make_packing_report(packing)});
}

}  // namespace

double available_host_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  double kib = 0;
  while (meminfo >> key >> kib) {
    if (key == "MemAvailable:") return kib * 1024.0;
    meminfo.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? static_cast<double>(pages) * static_cast<double>(page) : 0.0;
}

namespace {

// Host bytes a Voronoi grain takes while a scene is built: its cell in
// voro++, its core::Shape (about 24 vertices, 35 edges, 14 faces as Eigen
// vectors and loops) and the copies the scene, the engine's description and
// the shape table input hold.
constexpr double kBuildBytesPerGrain = 16 * 1024;

// A column whose packing alone cannot fit in this machine's memory is
// refused before it is built, with the estimate (the run's own buffers are
// checked by talus run: io::estimated_device_bytes).
void check_columns_fit_in_memory(const Scene& scene) {
  const double available = available_host_bytes();
  if (!(available > 0)) return;
  for (std::size_t i = 0; i < scene.generators.size(); ++i) {
    const ColumnGenerator& c = scene.generators[i];
    double area = 0.0;
    try {
      area = cross_section_of(c).area();
    } catch (const std::exception&) {
      continue;  // add_column names what is wrong with the section
    }
    const double grains = area * c.height / (c.cell_size * c.cell_size * c.cell_size) * (1.0 - c.removal_fraction);
    const double bytes = grains * kBuildBytesPerGrain;
    if (bytes <= available) continue;
    char text[512];
    std::snprintf(text, sizeof text,
                  "about %.3g grains: building them needs about %.3g GiB, more than the %.3g GiB this machine has "
                  "available: a coarser cell_size, a smaller column, or a machine with more memory",
                  grains, bytes / 1073741824.0, available / 1073741824.0);
    const std::string path = "generators[" + std::to_string(i) + "]";
    throw SceneError({scene.place_of(path + ".cell_size") + ": " + path + " (" + c.name + "): " + text});
  }
}

// A wall is an infinite plane with the grains on the side its normal points
// to. The schema refuses an explicit grain that starts inside a wall; a
// generated column may start touching one (its cells are eroded to the
// prism, so the lowest grains touch the base to round-off), never with a
// core behind it. The first such column is named, with its base_z.
void check_columns_on_the_grains_side(const Scene& scene, const BuiltScene& built) {
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const Wall& wall = scene.walls[w];
    const Eigen::Vector3d p(wall.point[0], wall.point[1], wall.point[2]);
    const Eigen::Vector3d n = Eigen::Vector3d(wall.normal[0], wall.normal[1], wall.normal[2]).normalized();
    for (std::size_t c = 0; c < scene.generators.size(); ++c) {
      std::size_t behind = 0;
      double depth = 0.0;
      for (const BuiltGrain& g : built.grains) {
        if (g.generator != static_cast<int>(c)) continue;
        const core::Shape& shape = built.shapes[static_cast<std::size_t>(g.shape)];
        const Eigen::Vector3d x(g.position[0], g.position[1], g.position[2]);
        const Eigen::Quaterniond q = to_eigen(g.orientation);
        double lowest = std::numeric_limits<double>::infinity();
        for (const Eigen::Vector3d& v : shape.vertices) lowest = std::min(lowest, n.dot(x + q * v - p));
        if (lowest < 0.0) ++behind, depth = std::max(depth, -lowest);
      }
      if (behind == 0) continue;
      const std::string path = "generators[" + std::to_string(c) + "]";
      throw SceneError({scene.place_of(path + ".base_z") + ": " + path + ".base_z: " + std::to_string(behind) +
                        " grains of column \"" + scene.generators[c].name + "\" start with their core behind wall \"" +
                        wall.name + "\" (by up to " + short_length(depth) +
                        "): move the column to the wall's side (base_z, center) or move the wall"});
    }
  }
}

}  // namespace

BuiltScene build_scene(Scene& scene) {
  check_columns_fit_in_memory(scene);
  BuiltScene built;
  for (std::size_t i = 0; i < scene.generators.size(); ++i) add_column(scene, i, built);
  for (std::size_t i = 0; i < scene.grains.size(); ++i) add_explicit_grain(scene, i, built);

  const double inf = std::numeric_limits<double>::infinity();
  built.lo = {inf, inf, inf};
  built.hi = {-inf, -inf, -inf};
  for (const BuiltGrain& g : built.grains) {
    // The true extent: world core vertices grown by the sphero-radius.
    const core::Shape& shape = built.shapes[static_cast<std::size_t>(g.shape)];
    const Eigen::Quaterniond q = to_eigen(g.orientation);
    const Eigen::Vector3d x(g.position[0], g.position[1], g.position[2]);
    for (const Eigen::Vector3d& v : shape.vertices) {
      const Eigen::Vector3d p = x + q * v;
      for (int a = 0; a < 3; ++a) {
        built.lo[a] = std::min(built.lo[a], p[a] - shape.sphero_radius);
        built.hi[a] = std::max(built.hi[a], p[a] + shape.sphero_radius);
      }
    }
    built.solid_volume += g.volume;
    built.total_mass += g.mass;
  }
  check_columns_on_the_grains_side(scene, built);

  // The engine's own defaults, made explicit (core/shape.hpp).
  if (!scene.simulation.skin) scene.simulation.skin = core::default_skin(built.shapes);
  if (!scene.simulation.pairs_per_grain) scene.simulation.pairs_per_grain = core::default_pairs_per_grain(built.shapes);
  if (!scene.domain.lo) {
    const double ex = built.hi[0] - built.lo[0], ey = built.hi[1] - built.lo[1], ez = built.hi[2] - built.lo[2];
    const double side = 2.0 * ez + std::max(ex, ey);
    scene.domain.lo = Vector3{built.lo[0] - side, built.lo[1] - side, built.lo[2] - 0.1 * ez};
    scene.domain.hi = Vector3{built.hi[0] + side, built.hi[1] + side, built.hi[2] + ez};
  }

  return built;
}

double estimated_bytes_per_grain(const Scene& scene, bool polyhedra) {
  // State: 4 Vec3 + Quat + force, torque, inertia (Vec3) + mass, radius + 2 ints.
  const double state = 8 * 3 * 8 + 4 * 8 + 2 * 8 + 2 * 4;
  // Candidate pairs: two ints, a force record (two Vec3 + torque Vec3) and a history Vec3 per slot.
  const double pairs = static_cast<double>(scene.simulation.pairs_per_grain.value_or(polyhedra ? 16 : 8)) *
                       (2 * 4 + 9 * 8 + 3 * 8);
  // Polyhedra: listed feature pairs (two feature ids, a history Vec3 and a force record each).
  const double features =
      polyhedra ? static_cast<double>(scene.simulation.feature_pairs_per_grain) * (4 * 4 + 3 * 8 + 9 * 8) : 0.0;
  return state + pairs + features;
}

double estimated_device_bytes(const Scene& scene, const BuiltScene& built) {
  const bool polyhedra = !core::all_spheres(built.shapes);
  double shapes = 0.0;
  for (const core::Shape& s : built.shapes) {
    std::size_t face_entries = 0;
    for (const auto& f : s.faces) face_entries += f.loop.size();
    shapes += static_cast<double>(s.vertices.size() * 24 + s.edges.size() * 8 + s.faces.size() * 32 +
                                  face_entries * 4 + 16);
  }
  return static_cast<double>(built.grains.size()) * estimated_bytes_per_grain(scene, polyhedra) + shapes;
}

}  // namespace talus::io
