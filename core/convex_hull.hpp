#pragma once
// Convex polyhedra from half-spaces and from point sets. Both run on voro++'s
// cell-cutting (a voro++ cell is a convex polyhedron cut by planes), in
// coordinates scaled to O(1) so that voro++'s absolute tolerance (1e-11) acts
// as a relative one.
#include <Eigen/Core>

#include <optional>
#include <vector>

namespace voro {
class voronoicell_neighbor;
}

namespace talus::core {

// Half-space normal.dot(x) <= offset; normal need not be unit.
struct HalfSpace {
  Eigen::Vector3d normal;
  double offset;
};

// Vertices and face loops (counter-clockwise seen from outside) of a convex
// polyhedron. `face_plane[f]` is the index of the input half-space that made
// face f in intersect_halfspaces (-1 for a face of the bounding box, and for
// every face of convex_hull and polyhedron_from_voro_cell).
struct Polyhedron {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::vector<int>> loops;
  std::vector<int> face_plane;
};

// Intersection of the half-spaces, known to lie inside the axis-aligned box
// [box_min, box_max]. Returns std::nullopt if the intersection is empty (or
// thinner than ~1e-11 of the box size). A face from the box in the result
// means the half-spaces alone do not bound the region inside the box.
std::optional<Polyhedron> intersect_halfspaces(const std::vector<HalfSpace>& halfspaces,
                                               const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max);

// Convex hull of the points (polar dual of the half-space intersection
// {y : (p - c).dot(y) <= 1}, c the mean point). Throws std::invalid_argument
// for fewer than 4 points or points that are (nearly, 1e-9 relative) coplanar.
// Hull vertices are recomputed, so they match input points to ~1e-12 relative.
Polyhedron convex_hull(const std::vector<Eigen::Vector3d>& points);

// A computed voro++ cell in world coordinates (voro++ stores its vertices
// relative to the particle at `particle`).
Polyhedron polyhedron_from_voro_cell(voro::voronoicell_neighbor& cell, const Eigen::Vector3d& particle);

}  // namespace talus::core
