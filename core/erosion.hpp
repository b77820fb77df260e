#pragma once
// Erosion of a convex core: every face plane moved inward by a distance r and
// the core recomputed by half-space intersection. Dilating the eroded core by
// r gives a grain inside the original polyhedron with the same outer faces
// (rounded edges and corners): "erode by r, dilate by r".
#include "core/shape.hpp"

#include <optional>
#include <string>

namespace talus::core {

struct ErosionResult {
  std::optional<Shape> shape;  // eroded core with sphero_radius = r, if valid
  std::string reason;          // why there is no shape (empty when there is)
};

// Erodes `cell` (its own sphero_radius is ignored; a polyhedral core is
// required) by r > 0 and returns the eroded core dilated by r. A cell whose
// inradius does not exceed r (empty or degenerate eroded core) gives no shape
// and a reason; so does an eroded core thinner than `min_thickness_ratio * r`
// (default 1e-6), which would be a numerically flat sliver.
ErosionResult erode(const Shape& cell, double r, double min_thickness_ratio = 1e-6);

}  // namespace talus::core
