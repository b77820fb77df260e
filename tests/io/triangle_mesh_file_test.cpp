// Triangle mesh files: a cube and a tetrahedron as ASCII STL, binary STL and
// OBJ give their vertices (merged) and triangles; every malformed file is
// refused with the file, the line or byte offset, and what is wrong.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <set>

#include "io/triangle_mesh_file.hpp"
#include "work_files.hpp"

namespace {

using talus::io::MeshFileError;
using talus::io::read_triangle_mesh;
using talus::io::TriangleMesh;
using talus::test::work_dir;
using talus::test::write_file;
using Point = std::array<double, 3>;
using Triangle = std::array<Point, 3>;

// A unit tetrahedron, counter-clockwise seen from outside.
const std::vector<Point> kTetrahedron = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const std::vector<std::array<int, 3>> kTetrahedronFaces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

// The unit cube [0, 1]^3: vertex k has x = bit 0, y = bit 1, z = bit 2;
// each face a quad, counter-clockwise seen from outside.
std::vector<Point> cube_vertices() {
  std::vector<Point> v;
  for (int k = 0; k < 8; ++k) v.push_back({double(k & 1), double((k >> 1) & 1), double((k >> 2) & 1)});
  return v;
}
const std::vector<std::array<int, 4>> kCubeQuads = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                    {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
std::vector<std::array<int, 3>> cube_triangles() {
  std::vector<std::array<int, 3>> t;
  for (const auto& q : kCubeQuads) {
    t.push_back({q[0], q[1], q[2]});
    t.push_back({q[0], q[2], q[3]});
  }
  return t;
}

std::string ascii_stl(const std::vector<Point>& v, const std::vector<std::array<int, 3>>& faces) {
  std::string out = "solid test\n";
  for (const auto& f : faces) {
    out += "  facet normal 0 0 0\n    outer loop\n";
    for (const int i : f) {
      char line[128];
      std::snprintf(line, sizeof line, "      vertex %.17g %.17g %.17g\n", v[i][0], v[i][1], v[i][2]);
      out += line;
    }
    out += "    endloop\n  endfacet\n";
  }
  return out + "endsolid test\n";
}

void append_u32(std::string& out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out += static_cast<char>((v >> (8 * k)) & 0xff);
}
void append_f32(std::string& out, float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  append_u32(out, bits);
}

// `header` fills the 80-byte header (a binary file may begin with "solid").
std::string binary_stl(const std::vector<Point>& v, const std::vector<std::array<int, 3>>& faces,
                       const std::string& header = "binary test") {
  std::string out = header;
  out.resize(80, ' ');
  append_u32(out, static_cast<std::uint32_t>(faces.size()));
  for (const auto& f : faces) {
    for (int k = 0; k < 3; ++k) append_f32(out, 0.0f);
    for (const int i : f)
      for (int a = 0; a < 3; ++a) append_f32(out, static_cast<float>(v[i][a]));
    out += std::string(2, '\0');
  }
  return out;
}

std::string obj_file(const std::vector<Point>& v, const std::vector<std::vector<int>>& faces) {
  std::string out = "# test\no test\n";
  for (const auto& p : v) {
    char line[128];
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p[0], p[1], p[2]);
    out += line;
  }
  for (const auto& f : faces) {
    out += "f";
    for (const int i : f) out += " " + std::to_string(i + 1);
    out += "\n";
  }
  return out;
}

std::filesystem::path write_bytes(const std::string& name, const std::string& bytes) {
  const std::filesystem::path path = work_dir() / name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

// The triangles as point triples, for comparing meshes whatever their vertex order.
std::vector<Triangle> triangles_of(const TriangleMesh& mesh) {
  std::vector<Triangle> out;
  for (const auto& t : mesh.triangles) out.push_back({mesh.vertices.at(t[0]), mesh.vertices.at(t[1]), mesh.vertices.at(t[2])});
  return out;
}
std::vector<Triangle> triangles_of(const std::vector<Point>& v, const std::vector<std::array<int, 3>>& faces) {
  std::vector<Triangle> out;
  for (const auto& f : faces) out.push_back({v[f[0]], v[f[1]], v[f[2]]});
  return out;
}

// Every vertex once, and exactly the expected triangles in the file's order and winding.
void expect_mesh(const TriangleMesh& mesh, const std::vector<Point>& v, const std::vector<std::array<int, 3>>& faces) {
  EXPECT_EQ(mesh.vertices.size(), v.size());
  EXPECT_EQ(std::set<Point>(mesh.vertices.begin(), mesh.vertices.end()), std::set<Point>(v.begin(), v.end()));
  EXPECT_EQ(triangles_of(mesh), triangles_of(v, faces));
}

std::string error_of(const std::filesystem::path& path) {
  try {
    read_triangle_mesh(path.string());
  } catch (const MeshFileError& error) {
    return error.what();
  }
  return "";
}

}  // namespace

TEST(MeshFile, AsciiStlTetrahedronAndCube) {
  expect_mesh(read_triangle_mesh(write_file("tetrahedron.stl", ascii_stl(kTetrahedron, kTetrahedronFaces)).string()),
              kTetrahedron, kTetrahedronFaces);
  const TriangleMesh cube = read_triangle_mesh(write_file("cube.stl", ascii_stl(cube_vertices(), cube_triangles())).string());
  expect_mesh(cube, cube_vertices(), cube_triangles());
  EXPECT_EQ(cube.triangles.size(), 12u);
  // Vertices in the order of first use: the first facet's three.
  EXPECT_EQ(cube.vertices[0], (Point{0, 0, 0}));
  EXPECT_EQ(cube.vertices[1], (Point{0, 1, 0}));
  EXPECT_EQ(cube.vertices[2], (Point{1, 1, 0}));
}

TEST(MeshFile, AsciiStlKeywordsInAnyCaseAndSeveralSolids) {
  std::string text = ascii_stl(kTetrahedron, {kTetrahedronFaces[0], kTetrahedronFaces[1]});
  text += ascii_stl(kTetrahedron, {kTetrahedronFaces[2], kTetrahedronFaces[3]});
  for (const char* keyword : {"facet", "vertex"}) {
    std::string upper = keyword;
    for (char& c : upper) c = static_cast<char>(std::toupper(c));
    for (std::size_t at = text.find(keyword); at != std::string::npos; at = text.find(keyword, at + 1))
      text.replace(at, upper.size(), upper);
  }
  expect_mesh(read_triangle_mesh(write_file("two_solids.stl", text).string()), kTetrahedron, kTetrahedronFaces);
}

TEST(MeshFile, BinaryStlTetrahedronAndCube) {
  expect_mesh(read_triangle_mesh(write_bytes("tetrahedron_binary.stl", binary_stl(kTetrahedron, kTetrahedronFaces)).string()),
              kTetrahedron, kTetrahedronFaces);
  expect_mesh(read_triangle_mesh(write_bytes("cube_binary.stl", binary_stl(cube_vertices(), cube_triangles())).string()),
              cube_vertices(), cube_triangles());
}

// Binary by its size, not by its first word: many exporters begin the header with "solid".
TEST(MeshFile, BinaryStlWhoseHeaderBeginsWithSolid) {
  const std::string bytes = binary_stl(kTetrahedron, kTetrahedronFaces, "solid exported by some program");
  expect_mesh(read_triangle_mesh(write_bytes("solid_header.stl", bytes).string()), kTetrahedron, kTetrahedronFaces);
}

// Float coordinates are read exactly (0.1f widened to double, not 0.1).
TEST(MeshFile, BinaryStlCoordinatesAreTheFloatsWidened) {
  std::vector<Point> v = kTetrahedron;
  v[1] = {0.1, 0, 0};
  const TriangleMesh mesh = read_triangle_mesh(write_bytes("float.stl", binary_stl(v, kTetrahedronFaces)).string());
  bool found = false;
  for (const Point& p : mesh.vertices) found = found || p[0] == static_cast<double>(0.1f);
  EXPECT_TRUE(found);
}

TEST(MeshFile, ObjCubeOfQuadsIsFanTriangulated) {
  std::vector<std::vector<int>> quads;
  for (const auto& q : kCubeQuads) quads.push_back({q[0], q[1], q[2], q[3]});
  const TriangleMesh mesh = read_triangle_mesh(write_file("cube.obj", obj_file(cube_vertices(), quads)).string());
  expect_mesh(mesh, cube_vertices(), cube_triangles());
}

TEST(MeshFile, ObjIndexFormsAndNegativeIndices) {
  // The tetrahedron with texture and normal references, relative indices and a pentagon-free fan.
  const std::string text =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1 1.0\n"
      "vt 0 0\nvn 0 0 1\n"
      "f 1/1/1 3/1/1 2/1/1\n"
      "f 1//1 2//1 4//1\n"
      "f -4/1 -1/1 -2/1\n"
      "s off\ng side\nusemtl none\n"
      "f -3 -2 -1   # the last face\n";
  expect_mesh(read_triangle_mesh(write_file("tetrahedron.obj", text).string()), kTetrahedron, kTetrahedronFaces);
}

TEST(MeshFile, EqualVerticesAreMergedWithNegativeZeroAsZero) {
  // Two facets that share an edge, one writing -0 where the other writes 0.
  const std::string text =
      "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n"
      "facet normal 0 0 1\nouter loop\nvertex 1 -0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid s\n";
  const TriangleMesh mesh = read_triangle_mesh(write_file("merge.stl", text).string());
  EXPECT_EQ(mesh.vertices.size(), 4u);
  ASSERT_EQ(mesh.triangles.size(), 2u);
  EXPECT_EQ(mesh.triangles[1][0], mesh.triangles[0][1]);
  EXPECT_EQ(mesh.triangles[1][2], mesh.triangles[0][2]);
}

// Each malformed file: the message names the file, the place and what is wrong.
TEST(MeshFile, MalformedFilesAreRefusedWithTheReason) {
  const std::string tetrahedron = ascii_stl(kTetrahedron, kTetrahedronFaces);
  const std::string binary = binary_stl(kTetrahedron, kTetrahedronFaces);
  auto replaced = [](std::string text, const std::string& from, const std::string& to) {
    text.replace(text.find(from), from.size(), to);
    return text;
  };
  struct Case {
    std::string name, bytes, message;
  };
  std::string nan_binary = binary;
  {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::uint32_t bits;
    std::memcpy(&bits, &nan, sizeof bits);
    for (int k = 0; k < 4; ++k) nan_binary[84 + 50 + 12 + 4 + k] = static_cast<char>((bits >> (8 * k)) & 0xff);
  }
  const std::vector<Case> cases = {
      {"truncated.stl", binary.substr(0, binary.size() - 7),
       ": byte offset 234: truncated binary STL: the header counts 4 triangles (284 bytes), the file has 277 bytes "
       "and ends inside triangle 3"},
      {"truncated_solid.stl",
       binary_stl(kTetrahedron, kTetrahedronFaces, "solid exported by some program").substr(0, 250),
       ": byte offset 234: truncated binary STL: the header counts 4 triangles"},
      {"trailing.stl", binary + "xy", ": byte offset 284: binary STL with 2 bytes after the 4 triangles"},
      {"short.stl", "abc", ": byte offset 3: truncated binary STL: 3 bytes, less than its 84-byte header"},
      {"empty.stl", "", ": byte offset 0: the file is empty"},
      {"nan_binary.stl", nan_binary, ": byte offset 146: non-finite coordinates (0, nan, 0) (vertex 0 of triangle 1)"},
      {"word.stl", replaced(tetrahedron, "vertex 1 0 0", "vertex 1 zero 0"), ":6: expected a number, got \"zero\""},
      {"nan.stl", replaced(tetrahedron, "vertex 1 0 0", "vertex 1 nan 0"), ":6: non-finite coordinates (1, nan, 0)"},
      {"inf.obj", "v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n", ":2: non-finite coordinates (1, inf, 0)"},
      {"keyword.stl", replaced(tetrahedron, "endloop", "end loop"), ":7: expected \"endloop\", got \"end\""},
      {"unfinished.stl", tetrahedron.substr(0, tetrahedron.rfind("endsolid")),
       ":29: the file ends before \"endsolid\""},
      {"quad.stl", replaced(tetrahedron, "    endloop", "      vertex 0 0 0\n    endloop"),
       ":7: a facet has exactly 3 vertices"},
      {"no_facets.stl", "solid empty\nendsolid empty\n", ": no triangles: the ASCII STL file holds no facet"},
      {"no_faces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n", ": no triangles: the OBJ file holds no facet"},
      {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n",
       ":4: vertex index out of range: 4, and the file lists 3 vertices"},
      {"negative_range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\nv 0 0 1\n",
       ":4: vertex index out of range: -4 counts back past the first of the 3 vertices listed before this line"},
      {"zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", ":4: vertex index 0: OBJ indices count from 1"},
      {"index_word.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", ":4: expected a vertex index"},
      {"number_word.obj", "v 0 0 0\nv 1 0,5 0\n", ":2: expected a number, got \"0,5\""},
      {"two_numbers.obj", "v 0 0\n", ":1: a vertex is \"v x y z\""},
      {"edge.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", ":3: a face needs at least 3 vertices, got 2"},
      {"mesh.ply", "ply\n", ": not a mesh file this reader knows: give an STL (.stl) or OBJ (.obj) file"},
  };
  for (const Case& c : cases) {
    const std::filesystem::path path = write_bytes(c.name, c.bytes);
    const std::string message = error_of(path);
    EXPECT_EQ(message.rfind(path.string(), 0), 0u) << c.name << ": names the file first: " << message;
    EXPECT_NE(message.find(path.string() + c.message), std::string::npos) << c.name << ": " << message;
  }
  const std::string missing = error_of(work_dir() / "missing.stl");
  EXPECT_NE(missing.find("missing.stl: cannot open the mesh file"), std::string::npos) << missing;
}
