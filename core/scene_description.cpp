#include "core/scene_description.hpp"

#include <kernels/constants.hpp>

#include "core/mass_properties.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace talus {

namespace {


bool finite3(const Array3& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); }

const char* const kAxisName[3] = {"x", "y", "z"};

Array3 unit(const Array3& a) {
  const double n = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  return n > 0 ? Array3{a[0] / n, a[1] / n, a[2] / n} : Array3{0, 0, 0};
}
Array3 cross3(const Array3& a, const Array3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot3(const Array3& a, const Array3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// A wall must look the same from every image of the domain: a plane's normal
// perpendicular to each periodic axis, a cylinder's axis along the one
// periodic axis, infinite; and its rotation, if any, must keep them so.
void validate_periodic_wall(const WallDescription& wall, std::size_t w, const std::array<bool, 3>& periodic) {
  constexpr double kTol = 1e-12;
  const std::string what = "wall " + std::to_string(w) + ": ";
  // One rotation axis over the whole schedule: then the checks on the
  // initial normal hold at every time.
  Array3 u{0, 0, 0};
  for (const WallSegmentDescription& seg : wall.motion_segments()) {
    const Array3 v = unit(seg.angular_velocity);
    if (v == Array3{0, 0, 0}) continue;
    if (u != Array3{0, 0, 0} && std::sqrt(dot3(cross3(u, v), cross3(u, v))) > kTol)
      throw std::invalid_argument(what + "its schedule turns it about more than one axis, in a periodic domain: "
                                  "give every rotating segment the same axis");
    u = v;
  }
  const Array3 n = unit(wall.normal);
  const bool turns = u[0] != 0 || u[1] != 0 || u[2] != 0;
  for (int a = 0; a < 3; ++a) {
    if (!periodic[a]) continue;
    Array3 e{0, 0, 0};
    e[a] = 1;
    if (wall.kind == WallKind::Plane) {
      if (std::fabs(n[a]) > kTol)
        throw std::invalid_argument(what + "a plane whose normal has a component along the periodic " +
                                    kAxisName[a] + " axis does not repeat with the period; make its normal "
                                    "perpendicular to " + kAxisName[a] + " or drop \"" + kAxisName[a] +
                                    "\" from domain.periodic");
      if (turns && (std::fabs(dot3(u, n) * u[a]) > kTol || std::fabs(dot3(e, cross3(u, n))) > kTol))
        throw std::invalid_argument(what + "its rotation turns its normal towards the periodic " + kAxisName[a] +
                                    " axis; rotate it about its normal or about " + kAxisName[a]);
    } else {
      const Array3 off = cross3(n, e);
      if (std::sqrt(dot3(off, off)) > kTol || wall.length != 0)
        throw std::invalid_argument(what + "a cylinder across periodic boundaries must be infinite (length 0) "
                                    "with its axis along the one periodic axis " + kAxisName[a] +
                                    "; align the axis or drop \"" + kAxisName[a] + "\" from domain.periodic");
      const Array3 tilt = cross3(u, e);
      if (turns && std::sqrt(dot3(tilt, tilt)) > kTol)
        throw std::invalid_argument(what + "a cylinder across periodic boundaries may rotate only about its axis " +
                                    kAxisName[a]);
    }
  }
}
Array3 to_array(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

void check_density(double density, const char* who) {
  if (!(density > 0) || !std::isfinite(density))
    throw std::invalid_argument(std::string(who) + ": density must be finite and > 0");
}

// A grain of its own shape (body frame, unit-density mass properties) at a
// pose; returns its index.
int push_grain(SceneDescription& scene, const core::Shape& body_shape, const Eigen::Vector3d& position,
               const Eigen::Quaterniond& orientation, const core::MassProperties& unit_mass, double density,
               int material_id) {
  const Eigen::Quaterniond q = orientation.normalized();
  GrainDescription g;
  g.shape_id = static_cast<int>(scene.shapes.size());
  g.position = to_array(position);
  g.orientation = {q.w(), q.x(), q.y(), q.z()};
  g.mass = density * unit_mass.volume;
  g.principal_inertia = to_array(density * unit_mass.principal_moments);
  g.material_id = material_id;
  scene.shapes.push_back(body_shape);
  scene.grains.push_back(g);
  return static_cast<int>(scene.grains.size()) - 1;
}

}  // namespace

int add_sphere(SceneDescription& scene, const Array3& centre, double radius, double density, int material_id,
               const Array3& velocity, const Array3& angular_velocity) {
  if (!(radius > 0) || !std::isfinite(radius)) throw std::invalid_argument("add_sphere: radius must be finite and > 0");
  check_density(density, "add_sphere");
  const bool reuse = !scene.grains.empty() && scene.shapes.size() > static_cast<std::size_t>(scene.grains.back().shape_id) &&
                     scene.shapes[scene.grains.back().shape_id].is_sphere() &&
                     scene.shapes[scene.grains.back().shape_id].sphero_radius == radius;
  GrainDescription g;
  if (reuse) {
    g.shape_id = scene.grains.back().shape_id;
  } else {
    g.shape_id = static_cast<int>(scene.shapes.size());
    scene.shapes.push_back(core::make_sphere_shape(radius));
  }
  g.position = centre;
  g.velocity = velocity;
  g.angular_velocity = angular_velocity;
  g.mass = 4.0 / 3.0 * kPi * radius * radius * radius * density;
  const double inertia = 0.4 * g.mass * radius * radius;
  g.principal_inertia = {inertia, inertia, inertia};
  g.material_id = material_id;
  scene.grains.push_back(g);
  return static_cast<int>(scene.grains.size()) - 1;
}

int add_grain(SceneDescription& scene, const core::Shape& shape, double density, int material_id,
              const Array3& position, const std::array<double, 4>& orientation) {
  check_density(density, "add_grain");
  const Eigen::Quaterniond placement =
      Eigen::Quaterniond(orientation[0], orientation[1], orientation[2], orientation[3]).normalized();
  const core::BodyFrameShape body = core::to_body_frame(shape);
  const Eigen::Vector3d offset(position[0], position[1], position[2]);
  return push_grain(scene, body.shape, offset + placement * body.position, placement * body.orientation,
                    body.mass, density, material_id);
}

void add_voronoi_packing(SceneDescription& scene, const core::Packing& packing, double density, int material_id) {
  check_density(density, "add_voronoi_packing");
  for (const core::Grain& grain : packing.grains)
    push_grain(scene, grain.shape, grain.position, grain.orientation, grain.mass, density, material_id);
}

void validate_scene(const SceneDescription& scene) {
  if (scene.grains.empty()) throw std::invalid_argument("scene has no grains");
  if (scene.shapes.empty()) throw std::invalid_argument("scene has no shapes");
  if (scene.materials.empty()) throw std::invalid_argument("scene has no grain material");
  for (std::size_t s = 0; s < scene.shapes.size(); ++s)
    if (!(scene.shapes[s].sphero_radius > 0) || !std::isfinite(scene.shapes[s].sphero_radius))
      throw std::invalid_argument("shape " + std::to_string(s) + ": sphero-radius must be finite and > 0 (got " +
                                  std::to_string(scene.shapes[s].sphero_radius) + " m); dilate the core");
  for (std::size_t m = 0; m < scene.materials.size(); ++m)
    validate_material(scene.materials[m], "grain material " + std::to_string(m));
  for (std::size_t w = 0; w < scene.walls.size(); ++w) {
    const auto& wall = scene.walls[w];
    validate_material(wall.material, "wall " + std::to_string(w));
    const double len = std::sqrt(wall.normal[0] * wall.normal[0] + wall.normal[1] * wall.normal[1] +
                                 wall.normal[2] * wall.normal[2]);
    if (!(len > 0) || !finite3(wall.point) || !finite3(wall.normal))
      throw std::invalid_argument("wall " + std::to_string(w) + ": needs a finite point and a non-zero normal");
    if (wall.kind == WallKind::Cylinder) {
      if (!(wall.radius > 0) || !std::isfinite(wall.radius) || !(wall.length >= 0) || !std::isfinite(wall.length))
        throw std::invalid_argument("wall " + std::to_string(w) +
                                    ": a cylinder needs a finite radius > 0 and a finite length >= 0 (0: infinite)");
      if (!wall.inside && !core::all_spheres(scene.shapes))
        throw std::invalid_argument(
            "wall " + std::to_string(w) +
            ": sphero-polyhedra against the outside of a cylinder need edge and face contacts with it, which "
            "talus does not have (only vertices touch walls); use spheres, or grains inside the cylinder");
    }
    if (wall.kind == WallKind::Mesh) {
      if (!(wall.sphero_radius > 0) || !std::isfinite(wall.sphero_radius))
        throw std::invalid_argument("wall " + std::to_string(w) + ": a mesh wall needs a finite sphero-radius > 0");
      if (wall.mesh_triangles.empty())
        throw std::invalid_argument("wall " + std::to_string(w) + ": a mesh wall needs at least one triangle");
      for (const Array3& v : wall.mesh_vertices)
        if (!finite3(v)) throw std::invalid_argument("wall " + std::to_string(w) + ": a mesh vertex is not finite");
      for (const auto& t : wall.mesh_triangles)
        for (int v : t)
          if (v < 0 || v >= static_cast<int>(wall.mesh_vertices.size()))
            throw std::invalid_argument("wall " + std::to_string(w) + ": a triangle names vertex " +
                                        std::to_string(v) + " of " + std::to_string(wall.mesh_vertices.size()));
    }
    if (!finite3(wall.velocity) || !finite3(wall.angular_velocity) || !finite3(wall.pivot) ||
        !(wall.motion_start >= 0) || !std::isfinite(wall.motion_start) || !std::isfinite(wall.motion_stop))
      throw std::invalid_argument("wall " + std::to_string(w) +
                                  ": its motion needs finite velocities, pivot and times, motion_start >= 0");
    double previous = 0;
    for (const WallSegmentDescription& seg : wall.schedule) {
      if (!(seg.start >= previous) || !(seg.stop > seg.start) || !std::isfinite(seg.stop) ||
          !finite3(seg.velocity) || !finite3(seg.angular_velocity))
        throw std::invalid_argument("wall " + std::to_string(w) +
                                    ": its schedule needs finite segments in time order from 0 s, each stop after "
                                    "its start, with finite velocities");
      previous = seg.stop;
    }
    if (!wall.schedule.empty() && (wall.velocity != Array3{0, 0, 0} || wall.angular_velocity != Array3{0, 0, 0}))
      throw std::invalid_argument("wall " + std::to_string(w) + ": a schedule and a single motion at once");
  }
  if (!finite3(scene.gravity)) throw std::invalid_argument("gravity must be finite");
  for (int a = 0; a < 3; ++a)
    if (!(scene.domain_hi[a] > scene.domain_lo[a]))
      throw std::invalid_argument("domain: upper corner must exceed the lower corner on every axis (set domain_lo/hi)");
  if (!(scene.skin >= 0) || !std::isfinite(scene.skin))
    throw std::invalid_argument("skin must be finite and >= 0 (0 selects the default)");
  if (scene.periodic[0] || scene.periodic[1] || scene.periodic[2]) {
    for (std::size_t w = 0; w < scene.walls.size(); ++w) validate_periodic_wall(scene.walls[w], w, scene.periodic);
    // The cell grid's cells are at least the largest cutoff 2 r_max + skin;
    // three of them per period keep a grain from meeting its own image or
    // two images of another (kernels/periodic_box.hpp).
    double r_max = 0;
    for (const core::Shape& s : scene.shapes) r_max = std::max(r_max, core::bounding_radius(s));
    const double skin = scene.skin > 0 ? scene.skin : core::default_skin(scene.shapes);
    const double least = 3 * (2 * r_max + skin);
    for (int a = 0; a < 3; ++a)
      if (scene.periodic[a] && !(scene.domain_hi[a] - scene.domain_lo[a] >= least))
        throw std::invalid_argument(std::string("domain.periodic: the period along ") + kAxisName[a] + " (" +
                                    std::to_string(scene.domain_hi[a] - scene.domain_lo[a]) +
                                    " m) must be at least 3 x (the largest bounding diameter plus the skin) = " +
                                    std::to_string(least) +
                                    " m, so that no grain meets its own image; widen domain.lo/hi along " +
                                    kAxisName[a]);
  }
  const int n_shapes = static_cast<int>(scene.shapes.size());
  for (std::size_t i = 0; i < scene.grains.size(); ++i) {
    const auto& g = scene.grains[i];
    const std::string what = "grain " + std::to_string(i);
    if (g.shape_id < 0 || g.shape_id >= n_shapes)
      throw std::invalid_argument(what + ": shape id " + std::to_string(g.shape_id) + " is not one of the " +
                                  std::to_string(n_shapes) + " shapes");
    if (!(g.mass > 0) || !std::isfinite(g.mass)) throw std::invalid_argument(what + ": mass must be finite and > 0");
    for (double I : g.principal_inertia)
      if (!(I > 0) || !std::isfinite(I)) throw std::invalid_argument(what + ": principal inertia must be finite and > 0");
    if (g.material_id < 0 || g.material_id >= static_cast<int>(scene.materials.size()))
      throw std::invalid_argument(what + ": material id " + std::to_string(g.material_id) + " is not one of the " +
                                  std::to_string(scene.materials.size()) + " materials");
    const auto& q = g.orientation;
    const double qn = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    if (!(std::fabs(qn - 1) < 1e-6)) throw std::invalid_argument(what + ": orientation is not a unit quaternion");
    if (!finite3(g.position) || !finite3(g.velocity) || !finite3(g.angular_velocity))
      throw std::invalid_argument(what + ": position and velocities must be finite");
    for (int a = 0; a < 3; ++a)
      if (g.position[a] < scene.domain_lo[a] || g.position[a] > scene.domain_hi[a])
        throw std::invalid_argument(what + ": centre lies outside the domain; enlarge domain_lo/domain_hi");
  }
}

double lightest_mass(const SceneDescription& scene) {
  double m = scene.grains.front().mass;
  for (const auto& g : scene.grains) m = std::min(m, g.mass);
  return m;
}

std::vector<WallSegmentDescription> WallDescription::motion_segments() const {
  if (!schedule.empty()) return schedule;
  if (velocity == Array3{0, 0, 0} && angular_velocity == Array3{0, 0, 0}) return {};
  WallSegmentDescription one;
  one.start = motion_start;
  one.stop = motion_stop > motion_start ? motion_stop : std::numeric_limits<double>::infinity();
  one.velocity = velocity;
  one.angular_velocity = angular_velocity;
  return {one};
}

bool WallDescription::moves() const {
  for (int a = 0; a < 3; ++a)
    if (velocity[a] != 0 || angular_velocity[a] != 0) return true;
  for (const WallSegmentDescription& seg : schedule)
    for (int a = 0; a < 3; ++a)
      if (seg.velocity[a] != 0 || seg.angular_velocity[a] != 0) return true;
  return false;
}

}  // namespace talus
