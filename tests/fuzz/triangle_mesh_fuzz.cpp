// libFuzzer target: the triangle mesh reader (io/triangle_mesh_file.hpp) on
// any bytes, as STL and as OBJ. A file it refuses must be refused with a
// MeshFileError; a mesh it accepts must hold a triangle, finite vertices and
// only indices of its vertices. Any other exception, a crash or a sanitizer
// report is a defect.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "io/triangle_mesh_file.hpp"

namespace {

void check(const talus::io::TriangleMesh& mesh) {
  if (mesh.triangles.empty()) std::abort();
  for (const auto& v : mesh.vertices)
    if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) std::abort();
  for (const auto& t : mesh.triangles)
    for (const std::int32_t i : t)
      if (i < 0 || static_cast<std::size_t>(i) >= mesh.vertices.size()) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    check(talus::io::read_stl(bytes, "fuzz.stl"));
  } catch (const talus::io::MeshFileError&) {
  }
  try {
    check(talus::io::read_obj(bytes, "fuzz.obj"));
  } catch (const talus::io::MeshFileError&) {
  }
  return 0;
}
