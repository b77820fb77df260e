#pragma once
// run.xdmf: lets ParaView (or VisIt) open run.h5. Two temporal collections:
// "grains", one Polyvertex grid per frame (positions, with the grains'
// bounding radius, id, shape and material, and the frame fields as point
// data; Glyph by "radius" draws them as spheres), and "surfaces", the
// triangulated outer surfaces of the frames that have them (at least the
// first and the last unless the scene says "none"); and "walls", the walls'
// triangulated surfaces (io/wall_surface.hpp) written inline, one grid for
// every time where no wall moves, else one per frame at its pose.
#include <cstdint>
#include <string>
#include <vector>

#include "io/h5_writer.hpp"
#include "io/surface_mesh.hpp"

namespace talus::io {

struct XdmfInput {
  std::string h5_name = "run.h5";  // relative to the .xdmf, so the run directory can move
  std::int64_t grain_count = 0;
  std::vector<double> frame_times;
  std::vector<std::string> fields;  // frame fields written in run.h5
  std::vector<SurfaceFrameRecord> surfaces;
  // None; one (static walls); or one per frame (moving walls). Triangles
  // carry the wall's index in the run's order as "wall".
  std::vector<SurfaceMesh> wall_surfaces;
};

std::string xdmf_text(const XdmfInput& input);
// Written as PATH.part, then renamed.
void write_xdmf(const std::string& path, const XdmfInput& input);

}  // namespace talus::io
