#pragma once
// Triangle meshes from files: STL (ASCII and binary) and Wavefront OBJ.
// Host code, independent of grains and walls: a grain's core is the convex
// hull of a mesh's vertices, a mesh wall would take the triangles as they are.
//
// STL is binary exactly when the file's size is 84 + 50 n for the triangle
// count n in its header (a binary file may itself begin with "solid"; ASCII
// text read as that count is a number in the hundreds of millions, so an
// ASCII file never has that size); else it is read as ASCII, unless it holds
// bytes no text holds (a binary file of the wrong size, refused as such).
// OBJ: `v x y z [w]` and `f a b c ...` lines (indices from 1, negative ones
// counted back from the last vertex, `a/t/n`, `a//n` forms); a polygon of k
// vertices becomes the fan of k - 2 triangles from its first vertex; every
// other line (vt, vn, o, g, s, usemtl, comments) is skipped.
#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace talus::io {

struct TriangleMesh {
  // Vertices bitwise equal (as read) are one vertex, in the order of first use.
  std::vector<std::array<double, 3>> vertices;
  // Vertex indices of each triangle, in the file's winding.
  std::vector<std::array<std::int32_t, 3>> triangles;
};

// A file that is not a mesh: the message names the file, the place (line, or
// byte offset for binary STL) and what is wrong.
class MeshFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class MeshFormat { Stl, Obj };

// The format of a file by its extension (.stl, .obj, any case); throws
// MeshFileError naming the accepted extensions for any other.
MeshFormat mesh_format_of(const std::string& path);

// Reads the file in the format of its extension. Throws MeshFileError for a
// file that cannot be opened, is malformed, holds a non-finite coordinate or
// no triangle.
TriangleMesh read_triangle_mesh(const std::string& path);

// The same from bytes already read; `name` is the file named in messages.
TriangleMesh read_stl(const std::string& bytes, const std::string& name);
TriangleMesh read_obj(const std::string& text, const std::string& name);

}  // namespace talus::io
