#pragma once
// Column cross-sections (convex polygons in the horizontal x-y plane) and the
// paper's measurement geometry: area A, centroid, R_equiv = sqrt(A / pi), and
// R_i(theta), the distance from the centroid (the column axis) to the boundary
// along the direction theta (radians, counter-clockwise from +x).
//
// Placement of the named shapes (centroid at the origin):
//   square(L)            edges parallel to x and y.
//   triangle(L)          equilateral, one vertex on +y ("vertex at the top").
//   rectangle(Lx, Ly)    length along x, width along y.
//   circle(R, n)         regular n-gon inscribed in the circle, a vertex on +x.
#include <Eigen/Core>

#include <string>
#include <vector>

namespace talus::core {

class CrossSection {
 public:
  enum class Kind { Square, Triangle, Rectangle, Circle, Polygon };

  static CrossSection square(double side);
  static CrossSection triangle(double side);
  static CrossSection rectangle(double length_x, double width_y);
  // Segments >= 3; circle_segments(R, d) picks a count for a grain size d.
  static CrossSection circle(double radius, int segments);
  // Any convex polygon, counter-clockwise, at least 3 vertices, not moved.
  static CrossSection polygon(std::vector<Eigen::Vector2d> vertices);

  Kind kind() const { return kind_; }
  const std::vector<Eigen::Vector2d>& vertices() const { return vertices_; }
  double area() const;
  Eigen::Vector2d centroid() const;
  double equivalent_radius() const;  // sqrt(A / pi)
  // Distance from the centroid to the boundary along theta.
  double radius_along(double theta) const;
  bool contains(const Eigen::Vector2d& p) const;
  // Outward unit normal and offset of edge k (from vertex k to k+1):
  // points p inside satisfy normal.dot(p) <= offset.
  Eigen::Vector2d edge_normal(int k) const;
  double edge_offset(int k) const;

  // The paper's measurement directions (radians in [0, 2 pi)): edge
  // directions are the edges' outward normals (from the centroid to the
  // nearest point of each edge's line: the edge midpoint for regular
  // polygons and rectangles, where R_i is smallest), vertex
  // directions to the vertices. For a rectangle the edge directions split
  // into the long-edge directions (along the long side: 0 and pi for Lx > Ly)
  // and the short-edge directions (along the short side: pi/2, 3 pi/2).
  // Circles have no named directions (empty lists).
  std::vector<double> edge_directions() const;
  std::vector<double> vertex_directions() const;
  std::vector<double> long_edge_directions() const;   // rectangles only
  std::vector<double> short_edge_directions() const;  // rectangles only

  std::string describe() const;

 private:
  CrossSection(Kind kind, std::vector<Eigen::Vector2d> vertices);
  Kind kind_;
  std::vector<Eigen::Vector2d> vertices_;
};

// Polygon segment count for a circle of radius R so that the polygon's
// sagitta R (1 - cos(pi / n)) stays below 1 % of the grain size d.
int circle_segments(double radius, double grain_size);

}  // namespace talus::core
