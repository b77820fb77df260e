#pragma once
// Triangulated outer surfaces of sphero-polyhedral grains for viewing
// (run.xdmf). The flat faces are exact (core faces moved out by r along their
// normals); each core edge's cylinder is replaced by its chord quad between
// the two moved faces and each vertex's sphere patch by a fan through the
// moved faces' corners, so the mesh is closed and lies within r (1 - cos of
// half the dihedral exterior angle) of the true surface. Spheres get no mesh:
// the viewer draws them as points with their radius.
#include <cstdint>
#include <vector>

#include "core/shape.hpp"
#include "io/scene.hpp"

namespace talus::io {

struct SurfaceMesh {
  std::vector<double> points;           // x, y, z per point
  std::vector<std::int64_t> triangles;  // three point indices per triangle
  std::vector<std::int64_t> grain;      // grain index per triangle
};

// Appends the surface of `shape` placed at (position, orientation) to `mesh`.
void append_grain_surface(const core::Shape& shape, const Vector3& position, const Quaternion& orientation,
                          std::int64_t grain_index, SurfaceMesh& mesh);

}  // namespace talus::io
