#include "core/erosion.hpp"

#include "core/convex_hull.hpp"

#include <cmath>
#include <stdexcept>

namespace talus::core {

ErosionResult erode(const Shape& cell, double r, double min_thickness_ratio) {
  if (!(r > 0.0) || !std::isfinite(r)) throw std::invalid_argument("erode: r must be finite and > 0");
  if (cell.is_sphere() || cell.faces.empty()) throw std::invalid_argument("erode: needs a polyhedral core");
  Eigen::Vector3d lo = cell.vertices[0];
  Eigen::Vector3d hi = cell.vertices[0];
  for (const auto& v : cell.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  // A margin so the box never cuts the eroded core, which lies inside the cell.
  const double pad = 0.05 * (hi - lo).maxCoeff();
  std::vector<HalfSpace> planes;
  planes.reserve(cell.faces.size());
  for (const Face& f : cell.faces) planes.push_back({f.normal, f.offset - r});
  const auto core = intersect_halfspaces(planes, lo.array() - pad, hi.array() + pad);
  ErosionResult out;
  if (!core) {
    out.reason = "cell inradius <= r: erosion by r leaves nothing";
    return out;
  }
  // Thinnest width of the eroded core over its face normals.
  double thinnest = INFINITY;
  for (std::size_t f = 0; f < core->loops.size(); ++f) {
    const int id = core->face_plane[f];
    if (id < 0) throw std::logic_error("erode: bounding box reached the eroded core");
    const Eigen::Vector3d& n = cell.faces[static_cast<std::size_t>(id)].normal;
    double lo_d = INFINITY;
    double hi_d = -INFINITY;
    for (const auto& v : core->vertices) {
      lo_d = std::min(lo_d, n.dot(v));
      hi_d = std::max(hi_d, n.dot(v));
    }
    thinnest = std::min(thinnest, hi_d - lo_d);
  }
  if (core->vertices.size() < 4 || core->loops.size() < 4 || thinnest <= min_thickness_ratio * r) {
    out.reason = "cell inradius ~ r: eroded core is flat (thickness " + std::to_string(thinnest) + " m)";
    return out;
  }
  try {
    out.shape = make_polyhedron_shape(core->vertices, core->loops, r);
    // Face planes are exactly the shifted input planes: keep them (no
    // re-fit from round-off vertex positions).
    for (std::size_t f = 0; f < out.shape->faces.size(); ++f) {
      const Face& src = cell.faces[static_cast<std::size_t>(core->face_plane[f])];
      if (out.shape->faces[f].normal.dot(src.normal) > 0.999) {
        out.shape->faces[f].normal = src.normal;
        out.shape->faces[f].offset = src.offset - r;
      }
    }
    validate_shape(*out.shape);
  } catch (const std::invalid_argument& e) {
    out.shape.reset();
    out.reason = std::string("eroded core is degenerate: ") + e.what();
  }
  return out;
}

}  // namespace talus::core
