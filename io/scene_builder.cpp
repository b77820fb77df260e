#include "io/scene_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <string>

#include <unistd.h>

#include "core/cross_section.hpp"
#include "core/mass_properties.hpp"
#include "core/random_placement.hpp"
#include "core/sphere_lattice.hpp"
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

core::CrossSection cross_section_of(const Generator& g) {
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

// A grain of a shape already in its body frame, its centre of mass at
// `centre`, turned by `orientation` (body -> world).
BuiltGrain body_frame_grain(int shape, const core::BodyFrameShape& body, const Eigen::Vector3d& centre,
                            const Eigen::Quaterniond& orientation, double density) {
  BuiltGrain g;
  g.shape = shape;
  g.position = to_array(centre);
  g.orientation = to_array(orientation.normalized());
  g.volume = body.mass.volume;
  g.mass = density * body.mass.volume;
  g.principal_inertia = to_array(density * body.mass.principal_moments);
  g.bounding_radius = core::bounding_radius(body.shape);
  return g;
}

// One grain from a shape in any frame placed by (position, orientation).
BuiltGrain place(BuiltScene& built, const core::Shape& shape, const Eigen::Vector3d& position,
                 const Eigen::Quaterniond& orientation, double density) {
  const core::BodyFrameShape body = core::to_body_frame(shape);
  built.shapes.push_back(body.shape);
  return body_frame_grain(static_cast<int>(built.shapes.size()) - 1, body, position + orientation * body.position,
                          orientation * body.orientation, density);
}

// A polyhedral core, the hull of the vertices times `scale`, dilated by r:
// the one path of explicit polyhedra, named shapes and fills.
core::Shape hull_shape(const std::vector<Vector3>& vertices, double scale, double r) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(vertices.size());
  for (const auto& v : vertices) points.emplace_back(scale * v[0], scale * v[1], scale * v[2]);
  return core::make_hull_shape(points, r);
}

// The shape of a sphere of radius r: spheres of one radius share it.
int sphere_shape(BuiltScene& built, double r) {
  for (std::size_t s = 0; s < built.shapes.size(); ++s)
    if (built.shapes[s].is_sphere() && built.shapes[s].sphero_radius == r) return static_cast<int>(s);
  built.shapes.push_back(core::make_sphere_shape(r));
  return static_cast<int>(built.shapes.size()) - 1;
}

// A sphere at rest; mass properties in closed form.
BuiltGrain sphere_grain(int shape, double r, const Vector3& position, double density) {
  BuiltGrain g;
  g.shape = shape;
  g.position = position;
  g.volume = 4.0 / 3.0 * kPi * r * r * r;
  g.mass = density * g.volume;
  const double inertia = 0.4 * g.mass * r * r;
  g.principal_inertia = {inertia, inertia, inertia};
  g.bounding_radius = r;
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
        g = sphere_grain(sphere_shape(built, e.radius), e.radius, e.position, material.density);
        g.orientation = e.orientation;
        break;
      }
      case GrainShapeKind::Box: {
        const double r = e.sphero_radius;
        g = place(built, core::make_box_shape(e.size[0] - 2 * r, e.size[1] - 2 * r, e.size[2] - 2 * r, r), position,
                  orientation, material.density);
        break;
      }
      case GrainShapeKind::Polyhedron: {
        g = place(built, hull_shape(e.vertices, 1.0, e.sphero_radius), position, orientation, material.density);
        break;
      }
      case GrainShapeKind::Named: {
        const NamedShape& shape = scene.shape_named(e.shape_name);
        g = place(built, hull_shape(shape.vertices, shape.scale, shape.sphero_radius), position, orientation,
                  material.density);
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
  const Generator& c = scene.generators[index];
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

// The bed of core/sphere_bed.hpp: the lattice of core/sphere_lattice.hpp and
// the side walls in the same order, so that a scene's bed and the core's bed
// of one spec start alike.
void add_sphere_bed(const Scene& scene, std::size_t index, BuiltScene& built) {
  const Generator& b = scene.generators[index];
  const std::size_t material = scene.material_index(b.material);
  const double density = scene.materials[material].density;
  const double r = 0.5 * b.diameter;
  core::SphereLattice lattice;
  lattice.count = b.count.value_or(0);
  lattice.across = b.across;
  lattice.diameter = b.diameter;
  lattice.spacing = b.spacing;
  lattice.jitter = b.jitter;
  lattice.seed = static_cast<std::uint64_t>(b.seed);
  const int shape = sphere_shape(built, r);
  const std::vector<std::array<double, 3>> centres = core::sphere_lattice_centres(lattice);
  built.grains.reserve(built.grains.size() + centres.size());
  for (const std::array<double, 3>& centre : centres) {
    BuiltGrain g = sphere_grain(shape, r, centre, density);
    g.material = static_cast<int>(material);
    g.generator = static_cast<int>(index);
    built.grains.push_back(g);
  }
  if (!b.side_walls) return;
  const double width = lattice.width();
  const auto wall = [&](const char* side, Vector3 point, Vector3 normal) {
    Wall wall;
    wall.name = b.name + "." + side;
    wall.point = wall.pivot = point;
    wall.normal = normal;
    wall.material = b.wall_material;
    built.walls.push_back(wall);
  };
  wall("x_lo", {0, 0, 0}, {1, 0, 0});
  wall("x_hi", {width, 0, 0}, {-1, 0, 0});
  wall("y_lo", {0, 0, 0}, {0, 1, 0});
  wall("y_hi", {0, width, 0}, {0, -1, 0});
}

// Tries at random places for one grain of a fill before the fill is refused.
constexpr int kFillTriesPerGrain = 1000;

// A fill: grains of one named shape, each scaled by s, turned at random and
// put where its bounding sphere lies inside the region and overlaps none
// placed before, this fill's or an earlier generator's
// (core/random_placement.hpp); all at rest. Random draws, in
// order per grain: s (unless one size), the rotation, the tries' places.
void add_fill(const Scene& scene, std::size_t index, BuiltScene& built) {
  const Generator& f = scene.generators[index];
  const std::string path = "generators[" + std::to_string(index) + "]";
  const std::string what = path + " (fill \"" + f.name + "\")";
  const NamedShape& named = scene.shape_named(f.shape);
  const std::size_t material = scene.material_index(f.material);
  const double density = scene.materials[material].density;
  const core::FillRegion region =
      f.region == FillRegionKind::Box
          ? core::FillRegion::box({f.lo[0], f.lo[1], f.lo[2]}, {f.hi[0], f.hi[1], f.hi[2]})
          : core::FillRegion::cylinder({f.axis[0], f.axis[1]}, f.cylinder_radius, f.z_range[0], f.z_range[1]);
  const std::string region_key = f.region == FillRegionKind::Box ? "hi" : "cylinder_radius";

  const auto body_at = [&](double s) {
    try {
      return core::to_body_frame(hull_shape(named.vertices, s * named.scale, s * named.sphero_radius));
    } catch (const std::invalid_argument& error) {
      throw SceneError({scene.place_of(path + ".shape") + ": " + what + ": cannot make shape \"" + named.name +
                        "\" at scale " + schema::format_number(s) + ": " + error.what()});
    }
  };
  const bool one_size = f.scale_min == f.scale_max;
  const core::BodyFrameShape largest = body_at(f.scale_max);
  // The hull of scaled points is the scaled hull up to round-off, hence the margin.
  const double largest_radius = core::bounding_radius(largest.shape) * (1.0 + 1e-9);
  if (!region.fits(largest_radius)) {
    char text[256];
    std::snprintf(text, sizeof text, "the grains' bounding sphere (diameter %.4g m at scale_max) does not fit in the "
                  "region: enlarge the region or scale the shape down", 2 * largest_radius);
    throw SceneError({scene.place_of(path + "." + region_key) + ": " + path + "." + region_key + ": " + what + ": " +
                      text});
  }
  core::SpherePlacement placement(region, largest_radius);
  // The grains of the generators before this one, by their bounding spheres.
  for (const BuiltGrain& g : built.grains)
    placement.add_obstacle({g.position[0], g.position[1], g.position[2]}, g.bounding_radius);
  std::mt19937_64 rng(static_cast<std::uint64_t>(f.seed));
  const int shared_shape = one_size ? static_cast<int>(built.shapes.size()) : -1;
  if (one_size) built.shapes.push_back(largest.shape);
  const double target_volume = f.solid_fraction.value_or(0.0) * region.volume();
  std::int64_t placed = 0;
  double placed_volume = 0.0;
  while (f.count ? placed < *f.count : placed_volume < target_volume) {
    const double s = one_size ? f.scale_max : f.scale_min + (f.scale_max - f.scale_min) * core::uniform01(rng);
    core::BodyFrameShape scaled;
    if (!one_size) scaled = body_at(s);
    const core::BodyFrameShape& body = one_size ? largest : scaled;
    const Eigen::Quaterniond orientation = core::uniform_rotation(rng);
    const double radius = std::min(core::bounding_radius(body.shape), largest_radius);
    const std::optional<Eigen::Vector3d> centre = placement.place(radius, rng, kFillTriesPerGrain);
    if (!centre) {
      const std::string key = f.count ? "count" : "solid_fraction";
      char text[640];
      std::snprintf(text, sizeof text,
                    "placed %lld grains (solid fraction %.3g of the region), and grain %lld found no free place in "
                    "%d random tries: random sequential placement of bounding spheres stops far below a jammed "
                    "packing (equal spheres: under 38 %% of the region in bounding spheres; these grains fill %.3g "
                    "of their bounding sphere). Lower %s, enlarge the region, or fill fewer grains higher up and let "
                    "them fall",
                    static_cast<long long>(placed), placed_volume / region.volume(), static_cast<long long>(placed + 1),
                    kFillTriesPerGrain,
                    body.mass.volume / (4.0 / 3.0 * kPi * radius * radius * radius), key.c_str());
      throw SceneError({scene.place_of(path + "." + key) + ": " + path + "." + key + ": " + what + ": " + text});
    }
    int shape = shared_shape;
    if (!one_size) {
      shape = static_cast<int>(built.shapes.size());
      built.shapes.push_back(body.shape);
    }
    BuiltGrain g = body_frame_grain(shape, body, *centre, orientation, density);
    g.material = static_cast<int>(material);
    g.generator = static_cast<int>(index);
    built.grains.push_back(g);
    ++placed;
    placed_volume += g.volume;
  }
  built.fills.push_back({f.name, placed, region.volume(), placed_volume});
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

// Host bytes a sphere of a bed takes while a scene is built: its BuiltGrain
// and the engine description's copies, with room (bench/README.md, "Memory
// per grain, measured").
constexpr double kBuildBytesPerSphere = 1024;

// A generator whose grains alone cannot fit in this machine's memory is
// refused before it is built, with the estimate (the run's own buffers are
// checked by talus run: io::estimated_device_bytes).
void check_generators_fit_in_memory(const Scene& scene) {
  const double available = available_host_bytes();
  if (!(available > 0)) return;
  for (std::size_t i = 0; i < scene.generators.size(); ++i) {
    const Generator& c = scene.generators[i];
    double grains = 0.0, bytes = 0.0;
    std::string key, fix;
    if (c.type == GeneratorType::SphereBed) {
      grains = static_cast<double>(c.count.value_or(0));
      bytes = grains * kBuildBytesPerSphere;
      key = "count";
      fix = "fewer spheres, or a machine with more memory";
    } else if (c.type == GeneratorType::Fill) {
      if (!c.count) continue;  // a solid fraction's count is known only as it is filled
      grains = static_cast<double>(*c.count);
      bytes = grains * kBuildBytesPerGrain;
      key = "count";
      fix = "fewer grains, or a machine with more memory";
    } else {
      double area = 0.0;
      try {
        area = cross_section_of(c).area();
      } catch (const std::exception&) {
        continue;  // add_column names what is wrong with the section
      }
      grains = area * c.height / (c.cell_size * c.cell_size * c.cell_size) * (1.0 - c.removal_fraction);
      bytes = grains * kBuildBytesPerGrain;
      key = "cell_size";
      fix = "a coarser cell_size, a smaller column, or a machine with more memory";
    }
    if (bytes <= available) continue;
    char text[512];
    std::snprintf(text, sizeof text,
                  "about %.3g grains: building them needs about %.3g GiB, more than the %.3g GiB this machine has "
                  "available: %s",
                  grains, bytes / 1073741824.0, available / 1073741824.0, fix.c_str());
    const std::string path = "generators[" + std::to_string(i) + "]";
    throw SceneError({scene.place_of(path + "." + key) + ": " + path + " (" + c.name + "): " + text});
  }
}

// A wall has the grains on the side its normal points to (Wall::distance >
// 0). The schema refuses an explicit grain that starts inside a wall; a
// generated column may start touching one (its cells are eroded to the
// prism, so the lowest grains touch the base to round-off), never with a
// core behind it; a sphere bed's centres stand clear of z = 0 and of its own
// side walls. The first generator with a core behind a wall of the scene's
// is named, with the key that moves it (a bed has none: the wall moves).
void check_generators_on_the_grains_side(const Scene& scene, const BuiltScene& built) {
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const Wall& wall = scene.walls[w];
    for (std::size_t c = 0; c < scene.generators.size(); ++c) {
      std::size_t behind = 0;
      double depth = 0.0;
      for (const BuiltGrain& g : built.grains) {
        if (g.generator != static_cast<int>(c)) continue;
        const core::Shape& shape = built.shapes[static_cast<std::size_t>(g.shape)];
        const Eigen::Vector3d x(g.position[0], g.position[1], g.position[2]);
        const Eigen::Quaterniond q = to_eigen(g.orientation);
        double lowest = std::numeric_limits<double>::infinity();
        for (const Eigen::Vector3d& v : shape.vertices) {
          const Eigen::Vector3d y = x + q * v;
          lowest = std::min(lowest, wall.distance({y[0], y[1], y[2]}));
        }
        if (lowest < 0.0) ++behind, depth = std::max(depth, -lowest);
      }
      if (behind == 0) continue;
      const Generator& g = scene.generators[c];
      const std::string path = "generators[" + std::to_string(c) + "]";
      const std::string by = " (by up to " + short_length(depth) + ")";
      if (g.type == GeneratorType::SphereBed) {
        const std::string wall_path = "walls[" + std::to_string(w) + "]";
        throw SceneError({scene.place_of(wall_path + ".point") + ": " + wall_path + ".point: " +
                          std::to_string(behind) + " spheres of sphere bed \"" + g.name +
                          "\" start with their centre behind wall \"" + wall.name + "\"" + by +
                          ": the bed stands on z = 0 with x and y in [0, across x spacing x diameter]; move the wall "
                          "(point, normal) so that the bed is on its side"});
      }
      if (g.type == GeneratorType::Fill) {
        const std::string key = g.region == FillRegionKind::Box ? "lo" : "z_range";
        throw SceneError({scene.place_of(path + "." + key) + ": " + path + "." + key + ": " + std::to_string(behind) +
                          " grains of fill \"" + g.name + "\" start with their core behind wall \"" + wall.name +
                          "\"" + by + ": move the region (" +
                          (g.region == FillRegionKind::Box ? "lo, hi" : "axis, cylinder_radius, z_range") +
                          ") to the wall's side or move the wall"});
      }
      throw SceneError({scene.place_of(path + ".base_z") + ": " + path + ".base_z: " + std::to_string(behind) +
                        " grains of column \"" + g.name + "\" start with their core behind wall \"" + wall.name +
                        "\"" + by + ": move the column to the wall's side (base_z, center) or move the wall"});
    }
  }
}

}  // namespace

BuiltScene build_scene(Scene& scene) {
  check_generators_fit_in_memory(scene);
  BuiltScene built;
  for (std::size_t i = 0; i < scene.generators.size(); ++i) {
    switch (scene.generators[i].type) {
      case GeneratorType::SphereBed: add_sphere_bed(scene, i, built); break;
      case GeneratorType::Fill: add_fill(scene, i, built); break;
      case GeneratorType::Column: add_column(scene, i, built); break;
    }
  }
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
  check_generators_on_the_grains_side(scene, built);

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
  // The step's footprint per grain, per candidate pair slot and per feature
  // pair slot, rounded up from its allocations (bench/README.md, "Memory per
  // grain, measured"); tests/io/memory_estimate_test.cpp holds the estimate
  // within 25 % above a run's allocations, so a change of the buffers that
  // outgrows these constants fails there.
  const double pair_slots = static_cast<double>(scene.simulation.pairs_per_grain.value_or(polyhedra ? 16 : 8));
  // Periodic axes: each grain's image, each pair slot's image base in both lists.
  const double periodic = scene.domain.periodic.empty() ? 0.0 : 24.0 + 48.0 * pair_slots;
  if (!polyhedra) return 512.0 + 160.0 * pair_slots + periodic;
  // Polyhedra: each candidate pair slot also holds its spring records (the
  // engine's count to start, kernels/polyhedral/feature_pair_history.hpp; a
  // run may grow them).
  const double springs = static_cast<double>(core::kSpringsPerPairAtStart);
  return 8192.0 + (145.0 + springs * kSpringRecordBytes) * pair_slots +
         kFeaturePairSlotBytes * static_cast<double>(scene.simulation.feature_pairs_per_grain) + periodic;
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
