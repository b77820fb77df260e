// STL and OBJ triangle meshes (io/triangle_mesh_file.hpp).
#include "io/triangle_mesh_file.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace talus::io {

namespace {

using Point = std::array<double, 3>;

// Vertices by value: one index for equal coordinates (-0 taken as 0).
class VertexMerger {
 public:
  explicit VertexMerger(TriangleMesh& mesh) : mesh_(mesh) {}
  std::int32_t index_of(Point p) {
    for (double& x : p) x += 0.0;  // -0 + 0 is +0: one vertex, whichever zero the file wrote
    const auto [it, inserted] = indices_.try_emplace(p, static_cast<std::int32_t>(mesh_.vertices.size()));
    if (inserted) mesh_.vertices.push_back(p);
    return it->second;
  }

 private:
  TriangleMesh& mesh_;
  std::map<Point, std::int32_t> indices_;
};

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

// A whole token as a double; false for anything else ("1.0x", "", "--1").
bool parse_double(const std::string& token, double& out) {
  const char* first = token.data();
  const char* last = token.data() + token.size();
  if (first != last && *first == '+') ++first;  // from_chars takes no '+'
  if (first == last) return false;
  const auto result = std::from_chars(first, last, out);
  return result.ec == std::errc() && result.ptr == last;
}

std::string coordinate_text(const Point& p) {
  std::ostringstream out;
  out << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return out.str();
}

bool finite(const Point& p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

void require_triangles(const TriangleMesh& mesh, const std::string& name, const std::string& format) {
  if (mesh.triangles.empty())
    throw MeshFileError(name + ": no triangles: the " + format + " file holds no facet; give a closed triangle mesh");
}

// ---------------------------------------------------------------- binary STL

constexpr std::size_t kStlHeaderBytes = 84;    // 80 bytes of header text, uint32 triangle count
constexpr std::size_t kStlTriangleBytes = 50;  // normal and 3 vertices as float32, uint16 attribute

std::uint32_t little_endian_u32(const std::string& bytes, std::size_t at) {
  std::uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(bytes[at + static_cast<std::size_t>(k)]);
  return v;
}

float little_endian_f32(const std::string& bytes, std::size_t at) {
  const std::uint32_t bits = little_endian_u32(bytes, at);
  float v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

std::uint64_t stl_triangle_count(const std::string& bytes) {
  return bytes.size() >= kStlHeaderBytes ? little_endian_u32(bytes, 80) : 0;
}

bool is_binary_stl(const std::string& bytes) {
  return bytes.size() >= kStlHeaderBytes &&
         bytes.size() == kStlHeaderBytes + kStlTriangleBytes * stl_triangle_count(bytes);
}

TriangleMesh read_binary_stl(const std::string& bytes, const std::string& name) {
  TriangleMesh mesh;
  VertexMerger merger(mesh);
  const std::uint64_t count = stl_triangle_count(bytes);
  for (std::uint64_t t = 0; t < count; ++t) {
    const std::size_t facet = kStlHeaderBytes + kStlTriangleBytes * static_cast<std::size_t>(t);
    std::array<std::int32_t, 3> triangle{};
    for (std::size_t k = 0; k < 3; ++k) {
      const std::size_t at = facet + 12 + 12 * k;  // after the facet normal
      const Point p{little_endian_f32(bytes, at), little_endian_f32(bytes, at + 4), little_endian_f32(bytes, at + 8)};
      if (!finite(p))
        throw MeshFileError(name + ": byte offset " + std::to_string(at) + ": non-finite coordinates " +
                            coordinate_text(p) + " (vertex " + std::to_string(k) + " of triangle " +
                            std::to_string(t) + "); every coordinate must be a finite number");
      triangle[k] = merger.index_of(p);
    }
    mesh.triangles.push_back(triangle);
  }
  require_triangles(mesh, name, "binary STL");
  return mesh;
}

// Why bytes that are not ASCII STL are not binary STL either.
[[noreturn]] void refuse_as_binary_stl(const std::string& bytes, const std::string& name) {
  if (bytes.size() < kStlHeaderBytes)
    throw MeshFileError(name + ": byte offset " + std::to_string(bytes.size()) + ": truncated binary STL: " +
                        std::to_string(bytes.size()) + " bytes, less than its 84-byte header (and no ASCII STL: it "
                        "does not begin with \"solid\")");
  const std::uint64_t count = stl_triangle_count(bytes);
  const std::uint64_t expected = kStlHeaderBytes + kStlTriangleBytes * count;
  if (bytes.size() < expected) {
    const std::uint64_t whole = (bytes.size() - kStlHeaderBytes) / kStlTriangleBytes;
    throw MeshFileError(name + ": byte offset " + std::to_string(kStlHeaderBytes + kStlTriangleBytes * whole) +
                        ": truncated binary STL: the header counts " + std::to_string(count) + " triangles (" +
                        std::to_string(expected) + " bytes), the file has " + std::to_string(bytes.size()) +
                        " bytes and ends inside triangle " + std::to_string(whole) +
                        "; write the file again (or export it as ASCII STL)");
  }
  throw MeshFileError(name + ": byte offset " + std::to_string(expected) + ": binary STL with " +
                      std::to_string(bytes.size() - expected) + " bytes after the " + std::to_string(count) +
                      " triangles its header counts; the size must be 84 + 50 x the count");
}

// ---------------------------------------------------------------- ASCII STL

// Whitespace-separated words with the line each starts on.
struct Word {
  std::string text;
  std::size_t line = 0;
};

std::vector<Word> words_of(const std::string& text) {
  std::vector<Word> words;
  std::size_t line = 1;
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == '\n') {
      ++line, ++i;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    const std::size_t start = i;
    while (i < text.size() && !std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    words.push_back({text.substr(start, i - start), line});
  }
  return words;
}

class AsciiStlReader {
 public:
  AsciiStlReader(const std::string& text, const std::string& name) : words_(words_of(text)), name_(name) {}

  TriangleMesh read() {
    TriangleMesh mesh;
    VertexMerger merger(mesh);
    expect("solid");
    skip_rest_of_line();  // the solid's name, any words
    while (true) {
      if (at_end()) fail("the file ends before \"endsolid\"");
      const std::string word = lower(next().text);
      if (word == "endsolid") {
        skip_rest_of_line();
        if (at_end()) break;
        expect("solid");  // another solid may follow
        skip_rest_of_line();
        continue;
      }
      if (word != "facet") fail_at(previous(), "expected \"facet\" or \"endsolid\", got \"" + previous().text + "\"");
      expect("normal");
      for (int k = 0; k < 3; ++k) number();  // recomputed from the vertices by whoever needs it
      expect("outer");
      expect("loop");
      std::array<std::int32_t, 3> triangle{};
      for (int k = 0; k < 3; ++k) {
        expect("vertex");
        const std::size_t line = peek_line();
        const Point p{number(), number(), number()};
        if (!finite(p))
          throw MeshFileError(name_ + ":" + std::to_string(line) + ": non-finite coordinates " + coordinate_text(p) +
                              "; every coordinate must be a finite number");
        triangle[static_cast<std::size_t>(k)] = merger.index_of(p);
      }
      if (!at_end() && lower(words_[position_].text) == "vertex")
        fail_at(words_[position_], "a facet has exactly 3 vertices (STL holds triangles only); got a fourth");
      expect("endloop");
      expect("endfacet");
      mesh.triangles.push_back(triangle);
    }
    require_triangles(mesh, name_, "ASCII STL");
    return mesh;
  }

 private:
  bool at_end() const { return position_ >= words_.size(); }
  const Word& next() { return words_[position_++]; }
  const Word& previous() const { return words_[position_ - 1]; }
  std::size_t peek_line() const { return at_end() ? last_line() : words_[position_].line; }
  std::size_t last_line() const { return words_.empty() ? 1 : words_.back().line; }

  [[noreturn]] void fail(const std::string& what) const {
    throw MeshFileError(name_ + ":" + std::to_string(last_line()) + ": " + what);
  }
  [[noreturn]] void fail_at(const Word& word, const std::string& what) const {
    throw MeshFileError(name_ + ":" + std::to_string(word.line) + ": " + what);
  }
  void expect(const char* keyword) {
    if (at_end()) fail(std::string("the file ends where \"") + keyword + "\" is expected");
    const Word& word = next();
    if (lower(word.text) != keyword)
      fail_at(word, std::string("expected \"") + keyword + "\", got \"" + word.text + "\"");
  }
  double number() {
    if (at_end()) fail("the file ends where a number is expected");
    const Word& word = next();
    double v = 0.0;
    if (!parse_double(word.text, v)) fail_at(word, "expected a number, got \"" + word.text + "\"");
    return v;
  }
  void skip_rest_of_line() {
    const std::size_t line = previous().line;
    while (!at_end() && words_[position_].line == line) ++position_;
  }

  std::vector<Word> words_;
  std::string name_;
  std::size_t position_ = 0;
};

// Whether the text, after leading whitespace, begins with the word "solid".
bool begins_with_solid(const std::string& bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[i]))) ++i;
  return lower(bytes.substr(i, 5)) == "solid" &&
         (i + 5 == bytes.size() || std::isspace(static_cast<unsigned char>(bytes[i + 5])));
}

// Bytes no text file holds: binary STL's floats and attribute words hold NUL
// bytes (every 0.0f, and the attribute, is all zeros).
bool holds_binary_bytes(const std::string& bytes) {
  return std::any_of(bytes.begin(), bytes.end(), [](char c) {
    const unsigned char u = static_cast<unsigned char>(c);
    return u < 0x20 && u != '\t' && u != '\n' && u != '\r' && u != '\f' && u != '\v';
  });
}

}  // namespace

TriangleMesh read_stl(const std::string& bytes, const std::string& name) {
  if (bytes.empty()) throw MeshFileError(name + ": byte offset 0: the file is empty; give an STL mesh (ASCII or binary)");
  if (is_binary_stl(bytes)) return read_binary_stl(bytes, name);
  // Not binary by its size: ASCII, unless it is a binary file of the wrong
  // size (whose header may begin with "solid" too).
  if (!begins_with_solid(bytes) || holds_binary_bytes(bytes)) refuse_as_binary_stl(bytes, name);
  return AsciiStlReader(bytes, name).read();
}

// ---------------------------------------------------------------- OBJ

TriangleMesh read_obj(const std::string& text, const std::string& name) {
  std::vector<Point> listed;  // every `v` in file order
  struct Face {
    std::vector<long long> references;  // resolved to 0-based indices into `listed`, maybe out of range
    std::size_t line = 0;
    std::size_t listed_before = 0;  // vertices listed before the face's line
  };
  std::vector<Face> faces;
  std::istringstream lines(text);
  std::string line_text;
  for (std::size_t line = 1; std::getline(lines, line_text); ++line) {
    const std::string place = name + ":" + std::to_string(line) + ": ";
    if (const std::size_t hash = line_text.find('#'); hash != std::string::npos) line_text.erase(hash);
    std::istringstream in(line_text);
    std::string keyword;
    if (!(in >> keyword)) continue;
    std::vector<std::string> fields;
    for (std::string field; in >> field;) fields.push_back(field);
    if (keyword == "v") {
      if (fields.size() != 3 && fields.size() != 4)
        throw MeshFileError(place + "a vertex is \"v x y z\" (an optional w after), got " +
                            std::to_string(fields.size()) + " numbers");
      Point p{};
      for (std::size_t k = 0; k < fields.size(); ++k) {
        double v = 0.0;
        if (!parse_double(fields[k], v))
          throw MeshFileError(place + "expected a number, got \"" + fields[k] + "\"");
        if (k < 3) p[k] = v;
      }
      if (!finite(p))
        throw MeshFileError(place + "non-finite coordinates " + coordinate_text(p) +
                            "; every coordinate must be a finite number");
      listed.push_back(p);
    } else if (keyword == "f") {
      if (fields.size() < 3)
        throw MeshFileError(place + "a face needs at least 3 vertices, got " + std::to_string(fields.size()));
      Face face;
      face.line = line;
      face.listed_before = listed.size();
      for (const std::string& field : fields) {
        const std::string index_text = field.substr(0, field.find('/'));  // "i", "i/t", "i//n", "i/t/n"
        long long index = 0;
        const auto result = std::from_chars(index_text.data(), index_text.data() + index_text.size(), index);
        if (index_text.empty() || result.ec != std::errc() || result.ptr != index_text.data() + index_text.size())
          throw MeshFileError(place + "expected a vertex index (an integer, optionally /texture/normal), got \"" +
                              field + "\"");
        if (index == 0) throw MeshFileError(place + "vertex index 0: OBJ indices count from 1 (negative: back from the last vertex)");
        // Negative: counted back from the last vertex listed so far.
        face.references.push_back(index > 0 ? index - 1 : static_cast<long long>(listed.size()) + index);
      }
      faces.push_back(std::move(face));
    }
  }
  TriangleMesh mesh;
  VertexMerger merger(mesh);
  for (const Face& face : faces) {
    std::vector<std::int32_t> loop;
    for (const long long reference : face.references) {
      if (reference < 0)
        throw MeshFileError(name + ":" + std::to_string(face.line) + ": vertex index out of range: " +
                            std::to_string(reference - static_cast<long long>(face.listed_before)) +
                            " counts back past the first of the " + std::to_string(face.listed_before) +
                            " vertices listed before this line");
      if (reference >= static_cast<long long>(listed.size()))
        throw MeshFileError(name + ":" + std::to_string(face.line) + ": vertex index out of range: " +
                            std::to_string(reference + 1) + ", and the file lists " + std::to_string(listed.size()) +
                            " vertices");
      loop.push_back(merger.index_of(listed[static_cast<std::size_t>(reference)]));
    }
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) mesh.triangles.push_back({loop[0], loop[k], loop[k + 1]});
  }
  require_triangles(mesh, name, "OBJ");
  return mesh;
}

MeshFormat mesh_format_of(const std::string& path) {
  const std::string extension = lower(std::filesystem::path(path).extension().string());
  if (extension == ".stl") return MeshFormat::Stl;
  if (extension == ".obj") return MeshFormat::Obj;
  throw MeshFileError(path + ": not a mesh file this reader knows: give an STL (.stl) or OBJ (.obj) file");
}

TriangleMesh read_triangle_mesh(const std::string& path) {
  const MeshFormat format = mesh_format_of(path);
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw MeshFileError(path + ": is a directory, not a mesh file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MeshFileError(path + ": cannot open the mesh file (does it exist, is it readable?)");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return format == MeshFormat::Stl ? read_stl(bytes.str(), path) : read_obj(bytes.str(), path);
}

}  // namespace talus::io
