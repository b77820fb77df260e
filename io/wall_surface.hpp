#pragma once
// Triangulated surfaces of the walls for viewing (run.xdmf's "walls"): an
// infinite plane as a square patch that covers the domain (centred where
// the domain's centre projects onto it, its side the domain's diagonal), a
// cylinder as a tube of 48 facets, a finite one over its length, an infinite
// one over the domain's diagonal about where the domain's centre projects
// onto its axis; a mesh as its own triangles.
#include <cstdint>

#include "io/scene.hpp"
#include "io/surface_mesh.hpp"

namespace talus::io {

// Appends `wall` placed with its point and direction (a plane's normal, a
// cylinder's axis) at `point` and `direction`, a mesh's triangles turned by
// `turn` about its point (its rotation since t = 0); the triangles carry
// `index`.
void append_wall_surface(const Wall& wall, const Vector3& point, const Vector3& direction, const Vector3& domain_lo,
                         const Vector3& domain_hi, std::int64_t index, SurfaceMesh& mesh,
                         const Quaternion& turn = {1.0, 0.0, 0.0, 0.0});

}  // namespace talus::io
