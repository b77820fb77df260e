#pragma once
// Sphero-polyhedral grain shape: a convex core polyhedron dilated by a sphere
// of radius `sphero_radius` (the grain is every point within that distance of
// the core).
//
// Layout contract (flattened later into device CSR tables, keep it plain):
//   vertices  core vertex positions.
//   edges     vertex index pairs {a, b} with a < b, one per core edge, sorted
//             ascending (lexicographic) and unique.
//   faces     convex polygons: `loop` lists vertex indices counter-clockwise
//             seen from outside (right-hand rule gives `normal`); `normal` is
//             the outward unit normal and `offset` the plane offset, so points
//             x of the face satisfy normal.dot(x) == offset and the core lies in
//             normal.dot(x) <= offset.
// Special cores: a sphere is one vertex, no edges, no faces. Every other core
// is a full-dimensional polyhedron (V - E + F == 2); flat or line cores are
// rejected at construction.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <vector>

namespace voro {
class voronoicell_neighbor;
}

namespace talus::core {

struct Face {
  std::vector<int> loop;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double offset = 0.0;
};

struct Shape {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 2>> edges;
  std::vector<Face> faces;
  double sphero_radius = 0.0;

  bool is_sphere() const { return vertices.size() == 1 && faces.empty(); }
};

// The radius of the dilated core about the body origin: the farthest core
// vertex plus the sphero-radius (a grain's bounding sphere, centred on its
// centre of mass).
double bounding_radius(const Shape& shape);

// The shape family a scene of these shapes runs on: spheres when every shape
// is a sphere, else sphero-polyhedra (a sphere is then a point core).
bool all_spheres(const std::vector<Shape>& shapes);

// Defaults of the step for these shapes (docs/time_step.md, "Skin"): the
// pair list skin (and feature listing margin) is 0.1 of the largest grain
// diameter for spheres and 0.1 of the largest bounding radius for
// sphero-polyhedra, whose listing cost grows with the margin; candidate pair
// slots per grain are 8 for spheres and 16 for sphero-polyhedra.
double default_skin(const std::vector<Shape>& shapes);
int default_pairs_per_grain(const std::vector<Shape>& shapes);
// Spring records per candidate grain pair of sphero-polyhedra at the start
// (kernels/polyhedral/feature_pair_history.hpp; they grow as a run needs):
// enough that a fresh Voronoi packing, whose neighbours face each other at
// zero gap, does not grow them at its first step (bench/OPTIMISATION.md,
// change 5, has the counts).
inline constexpr int kSpringsPerPairAtStart = 16;

// Rounded box: core box of edge lengths (a, b, c) centred at the origin,
// axis-aligned, dilated by r. Throws std::invalid_argument unless a, b, c > 0
// and r >= 0.
Shape make_box_shape(double a, double b, double c, double sphero_radius);

// Sphere of radius r centred at `centre` (single-vertex core). r > 0.
Shape make_sphere_shape(double sphero_radius, const Eigen::Vector3d& centre = Eigen::Vector3d::Zero());

// Convex hull of a point set (at least 4 points, not coplanar), dilated by r.
Shape make_hull_shape(const std::vector<Eigen::Vector3d>& points, double sphero_radius);

// Builds a core from vertex positions and face loops (any orientation, each
// face a planar convex polygon). Loops are reoriented counter-clockwise seen
// from outside, normals/offsets computed, edges derived. Throws
// std::invalid_argument on a loop of fewer than 3 vertices, a zero-area face,
// or a face set that is not a closed convex polyhedron.
Shape make_polyhedron_shape(std::vector<Eigen::Vector3d> vertices, const std::vector<std::vector<int>>& loops,
                            double sphero_radius);

// A computed voro++ cell of the particle at `particle` (voro++ stores cell
// vertices relative to it), in world coordinates, dilated by r.
Shape make_voro_cell_shape(voro::voronoicell_neighbor& cell, const Eigen::Vector3d& particle, double sphero_radius);

// Checks the layout contract above (indices in range, unit normals, vertices on
// their face planes, convex counter-clockwise loops, all vertices inside every face plane, Euler V - E + F = 2,
// each edge shared by exactly two faces). Throws std::invalid_argument naming
// the first violation. `tolerance` is relative to the core's size.
void validate_shape(const Shape& shape, double tolerance = 1e-9);

// Largest distance between core vertices (0 for a sphere).
double core_diameter(const Shape& shape);

// Heap + object bytes the shape occupies on the host.
std::size_t shape_memory_bytes(const Shape& shape);

}  // namespace talus::core
