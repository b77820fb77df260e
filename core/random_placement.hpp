#pragma once
// Random sequential placement of non-overlapping spheres in a region (a box
// or a vertical cylinder), and rotations uniform on SO(3): how a fill
// generator puts grains of any shape, each inside its bounding sphere, into a
// region at random. A sphere is tried at uniform random centres where it lies
// wholly inside the region, and kept at the first centre where it overlaps
// none placed before. Such placement stops short of jammed packings (for
// equal spheres it cannot pass about 38 % of the volume in spheres, and
// reaching that takes ever more tries), so dense packings are made by letting
// the grains fall.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <random>
#include <unordered_map>
#include <vector>

namespace talus::core {

struct FillRegion {
  enum class Kind { Box, Cylinder };
  Kind kind = Kind::Box;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  // box
  Eigen::Vector2d axis = Eigen::Vector2d::Zero();  // cylinder: its vertical axis at (x, y)
  double radius = 0.0;                              // cylinder
  double bottom = 0.0, top = 0.0;                   // cylinder: z range

  static FillRegion box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi);
  static FillRegion cylinder(const Eigen::Vector2d& axis, double radius, double bottom, double top);
  double volume() const;
  // Whether a sphere of radius r fits inside, anywhere.
  bool fits(double r) const;
  // Whether the sphere of radius r at c lies wholly inside.
  bool holds(const Eigen::Vector3d& c, double r) const;
};

// Uniform on [0, 1), from the 53 high bits of one draw (the same on every
// standard library, unlike std::uniform_real_distribution).
double uniform01(std::mt19937_64& rng);

// A rotation uniform on SO(3) (Shoemake's subgroup algorithm: three uniform
// draws), unit, w >= 0.
Eigen::Quaterniond uniform_rotation(std::mt19937_64& rng);

class SpherePlacement {
 public:
  // `largest_radius` bounds every sphere that will be placed (the grid of
  // the overlap search has cells of twice it).
  SpherePlacement(const FillRegion& region, double largest_radius);

  // The centre of a sphere of radius r (at most largest_radius) at the first
  // of at most `tries` uniform random centres where it is inside the region
  // and overlaps no sphere placed so far (touching is allowed), and keeps
  // it; nullopt where none of the tries is free.
  std::optional<Eigen::Vector3d> place(double r, std::mt19937_64& rng, int tries);

  // A sphere already there (another generator's grain), inside the region
  // or not, of any radius, which placed spheres do not overlap.
  void add_obstacle(const Eigen::Vector3d& centre, double r);

  // Spheres placed, and obstacles that reach into the region's bounding box.
  std::size_t count() const { return centres_.size() + large_.size(); }

 private:
  Eigen::Vector3d random_centre(double r, std::mt19937_64& rng) const;
  bool free(const Eigen::Vector3d& c, double r) const;
  std::int64_t cell_key(const Eigen::Vector3i& cell) const;
  Eigen::Vector3i cell_of(const Eigen::Vector3d& c) const;

  FillRegion region_;
  double largest_radius_;
  double cell_size_;
  Eigen::Vector3d origin_;
  std::vector<Eigen::Vector3d> centres_;
  std::vector<double> radii_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
  // Obstacles larger than largest_radius, which the cells' reach does not cover: checked one by one.
  std::vector<std::pair<Eigen::Vector3d, double>> large_;
};

}  // namespace talus::core
