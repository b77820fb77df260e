// The scene key table: every key, its kind, unit, default, range and meaning,
// with the accessors that move its value in and out of a Scene.
#include "io/scene_schema.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "io/triangle_mesh_file.hpp"

namespace talus::io::schema {

// ---------------------------------------------------------------- basics

std::string Range::text() const {
  auto bound = [](double v) {
    if (v == std::numeric_limits<double>::infinity()) return std::string("inf");
    if (v == -std::numeric_limits<double>::infinity()) return std::string("-inf");
    return format_number(v);
  };
  // Infinite bounds are never accepted (every value must be finite).
  const bool closed_min = min_inclusive && std::isfinite(min), closed_max = max_inclusive && std::isfinite(max);
  return std::string(closed_min ? "[" : "(") + bound(min) + ", " + bound(max) + (closed_max ? "]" : ")");
}

std::string Place::text() const {
  if (line == 0) return file;
  return file + ":" + std::to_string(line);
}

void Diagnostics::error(const Place& place, const std::string& key_path, const std::string& message) {
  std::string text = place.text();
  if (!text.empty()) text += ": ";
  if (!key_path.empty()) text += key_path + ": ";
  messages_.push_back(text + message);
}

const KeySpec* TableSpec::find(const std::string& key) const {
  for (const auto& spec : keys)
    if (spec.key == key) return &spec;
  return nullptr;
}

std::vector<std::string> TableSpec::key_names() const {
  std::vector<std::string> names;
  for (const auto& spec : keys) names.push_back(spec.key);
  return names;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string nearest(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const auto& candidate : candidates) {
    const std::size_t d = edit_distance(word, candidate);
    if (d < best_distance) {
      best_distance = d;
      best = candidate;
    }
  }
  return best;
}

std::string format_number(double value) {
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (std::isnan(value)) return "nan";
  // Shortest text that reads back to the same double, so a resolved scene
  // reproduces the run exactly; exponents without '+' and leading zeros.
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  std::string text(buffer, result.ptr);
  const std::size_t e = text.find('e');
  if (e != std::string::npos) {
    std::string mantissa = text.substr(0, e);
    std::string exponent = text.substr(e + 1);
    std::string sign;
    if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
      if (exponent[0] == '-') sign = "-";
      exponent.erase(0, 1);
    }
    while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
    text = mantissa + "e" + sign + exponent;
  }
  return text;
}

std::string format_real(double value) {
  std::string text = format_number(value);
  if (text.find_first_of(".en") == std::string::npos) text += ".0";  // keep it a TOML float
  return text;
}

namespace {

std::string quote(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof buffer, "\\u%04x", c);
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string numbers_text(const std::vector<double>& numbers) {
  std::string out = "[";
  for (std::size_t i = 0; i < numbers.size(); ++i) out += (i ? ", " : "") + format_real(numbers[i]);
  return out + "]";
}

}  // namespace

std::string to_toml(const KeySpec& spec, const Value& value) {
  switch (spec.kind) {
    case ValueKind::Real: return format_real(value.real);
    case ValueKind::RealOrAuto: return value.is_auto ? "\"auto\"" : format_real(value.real);
    case ValueKind::Integer: return std::to_string(value.integer);
    case ValueKind::Boolean: return value.text;
    case ValueKind::String: return quote(value.text);
    case ValueKind::Vector2:
    case ValueKind::Vector3:
    case ValueKind::Quaternion: return numbers_text(value.numbers);
    case ValueKind::StringList: {
      std::string out = "[";
      for (std::size_t i = 0; i < value.texts.size(); ++i) out += (i ? ", " : "") + quote(value.texts[i]);
      return out + "]";
    }
    case ValueKind::Vector2List:
    case ValueKind::Vector3List: {
      std::string out = "[";
      for (std::size_t i = 0; i < value.points.size(); ++i) out += (i ? ", " : "") + numbers_text(value.points[i]);
      return out + "]";
    }
  }
  return "";
}

std::string describe_kind(const KeySpec& spec) {
  auto choice_list = [&] {
    std::string out;
    for (std::size_t i = 0; i < spec.choices.size(); ++i) out += (i ? ", " : "") + quote(spec.choices[i]);
    return out;
  };
  switch (spec.kind) {
    case ValueKind::Real: return "a number";
    case ValueKind::RealOrAuto: return "a number or \"auto\"";
    case ValueKind::Integer: return "an integer";
    case ValueKind::Boolean: return "true or false";
    case ValueKind::String: return spec.choices.empty() ? "a string" : "one of " + choice_list();
    case ValueKind::Vector2: return "an array of 2 numbers [x, y]";
    case ValueKind::Vector3: return "an array of 3 numbers [x, y, z]";
    case ValueKind::Quaternion: return "an array of 4 numbers [w, x, y, z]";
    case ValueKind::StringList: return "an array of strings, each one of " + choice_list();
    case ValueKind::Vector2List: return "an array of points [[x, y], ...]";
    case ValueKind::Vector3List: return "an array of points [[x, y, z], ...]";
  }
  return "";
}

// ---------------------------------------------------------------- accessors

namespace {

Value make(double v) {
  Value x;
  x.real = v;
  return x;
}
Value make(std::int64_t v) {
  Value x;
  x.integer = v;
  return x;
}
Value make(const std::string& v) {
  Value x;
  x.text = v;
  return x;
}
Value make(bool v) {
  Value x;
  x.text = v ? "true" : "false";
  return x;
}
template <std::size_t N>
Value make(const std::array<double, N>& v) {
  Value x;
  x.numbers.assign(v.begin(), v.end());
  return x;
}
Value make(const std::vector<std::string>& v) {
  Value x;
  x.texts = v;
  return x;
}
template <std::size_t N>
Value make(const std::vector<std::array<double, N>>& v) {
  Value x;
  for (const auto& p : v) x.points.emplace_back(p.begin(), p.end());
  return x;
}

void take(const Value& x, double& v) { v = x.real; }
void take(const Value& x, std::int64_t& v) { v = x.integer; }
void take(const Value& x, std::string& v) { v = x.text; }
void take(const Value& x, bool& v) { v = x.text == "true"; }
template <std::size_t N>
void take(const Value& x, std::array<double, N>& v) {
  for (std::size_t i = 0; i < N; ++i) v[i] = x.numbers.at(i);
}
void take(const Value& x, std::vector<std::string>& v) { v = x.texts; }
template <std::size_t N>
void take(const Value& x, std::vector<std::array<double, N>>& v) {
  v.clear();
  for (const auto& p : x.points) {
    std::array<double, N> q{};
    for (std::size_t i = 0; i < N; ++i) q[i] = p.at(i);
    v.push_back(q);
  }
}

template <class Elem>
using ElemAt = Elem& (*)(Scene&, std::size_t);

SimulationSettings& simulation_at(Scene& s, std::size_t) { return s.simulation; }
Scene& root_at(Scene& s, std::size_t) { return s; }
Material& material_at(Scene& s, std::size_t i) { return s.materials.at(i); }
Wall& wall_at(Scene& s, std::size_t i) { return s.walls.at(i); }
Generator& generator_at(Scene& s, std::size_t i) { return s.generators.at(i); }
ExplicitGrain& grain_at(Scene& s, std::size_t i) { return s.grains.at(i); }
NamedShape& shape_at(Scene& s, std::size_t i) { return s.shapes.at(i); }
OutputSettings& output_at(Scene& s, std::size_t) { return s.output; }
DomainSettings& domain_at(Scene& s, std::size_t) { return s.domain; }

// Fluent construction of one KeySpec.
struct Key {
  KeySpec spec;
  Key& unit(std::string u) {
    spec.unit = std::move(u);
    return *this;
  }
  Key& by_default(Value v) {
    spec.presence = Presence::Default;
    spec.default_value = std::move(v);
    return *this;
  }
  Key& derived(std::string doc) {
    spec.presence = Presence::Derived;
    spec.default_doc = std::move(doc);
    return *this;
  }
  Key& optional(std::string doc) {
    spec.presence = Presence::Optional;
    spec.default_doc = std::move(doc);
    return *this;
  }
  Key& range(double lo, double hi, bool lo_in, bool hi_in) {
    spec.range = Range{lo, hi, lo_in, hi_in};
    return *this;
  }
  Key& positive() { return range(0.0, std::numeric_limits<double>::infinity(), false, true); }
  Key& non_negative() { return range(0.0, std::numeric_limits<double>::infinity(), true, true); }
  Key& choices(std::vector<std::string> c) {
    spec.choices = std::move(c);
    return *this;
  }
  Key& at_least(std::size_t n) {
    spec.min_count = n;
    return *this;
  }
  Key& when(std::string key, std::vector<std::string> values) {
    spec.condition_key = std::move(key);
    spec.condition_values = std::move(values);
    return *this;
  }
  operator KeySpec() const { return spec; }
};

// Setting and reading an element's member from a Value: an optional member
// is absent (no value) until the file or a default gives it.
template <class T>
void assign(const Value& v, T& member) {
  take(v, member);
}
template <class T>
void assign(const Value& v, std::optional<T>& member) {
  T x{};
  take(v, x);
  member = x;
}
template <class T>
std::optional<Value> value_of(const T& member) {
  return make(member);
}
template <class T>
std::optional<Value> value_of(const std::optional<T>& member) {
  if (!member) return std::nullopt;
  return make(*member);
}

// The one accessor key: name, kind, description, and the setter and getter
// of the element's member (plain or std::optional).
template <class Elem, class Field>
Key field(ElemAt<Elem> at, Field Elem::*member, ValueKind kind, std::string key, std::string description) {
  Key k;
  k.spec.key = std::move(key);
  k.spec.kind = kind;
  k.spec.description = std::move(description);
  k.spec.set = [at, member](Scene& s, std::size_t i, const Value& v) { assign(v, at(s, i).*member); };
  k.spec.get = [at, member](const Scene& s, std::size_t i) -> std::optional<Value> {
    return value_of(at(const_cast<Scene&>(s), i).*member);
  };
  return k;
}

template <class Elem>
Key optional_real(ElemAt<Elem> at, std::optional<double> Elem::*member, std::string key, std::string description) {
  return field(at, member, ValueKind::Real, std::move(key), std::move(description));
}
template <class Elem>
Key optional_integer(ElemAt<Elem> at, std::optional<std::int64_t> Elem::*member, std::string key,
                     std::string description) {
  return field(at, member, ValueKind::Integer, std::move(key), std::move(description));
}
template <class Elem>
Key optional_vector3(ElemAt<Elem> at, std::optional<Vector3> Elem::*member, std::string key, std::string description) {
  return field(at, member, ValueKind::Vector3, std::move(key), std::move(description));
}

// An array of tables ([[name]]) over a vector member of the Scene.
template <class Elem>
TableSpec array_table(std::string name, std::vector<Elem> Scene::*elements, std::string description) {
  TableSpec t;
  t.name = std::move(name);
  t.is_array = true;
  t.description = std::move(description);
  t.count = [elements](const Scene& s) { return (s.*elements).size(); };
  t.append = [elements](Scene& s) { (s.*elements).emplace_back(); };
  return t;
}

template <class Elem, class Enum>
Key enum_field(ElemAt<Elem> at, Enum Elem::*member, std::vector<std::pair<std::string, Enum>> names, std::string key,
               std::string description) {
  Key k;
  k.spec.key = std::move(key);
  k.spec.kind = ValueKind::String;
  k.spec.description = std::move(description);
  for (const auto& entry : names) k.spec.choices.push_back(entry.first);
  k.spec.set = [at, member, names](Scene& s, std::size_t i, const Value& v) {
    for (const auto& entry : names)
      if (entry.first == v.text) at(s, i).*member = entry.second;
  };
  k.spec.get = [at, member, names](const Scene& s, std::size_t i) -> std::optional<Value> {
    const Enum current = at(const_cast<Scene&>(s), i).*member;
    for (const auto& entry : names)
      if (entry.second == current) return make(entry.first);
    return std::nullopt;
  };
  return k;
}

Value vec(std::vector<double> numbers) {
  Value v;
  v.numbers = std::move(numbers);
  return v;
}

// ---------------------------------------------------------------- checks

double norm3(const Vector3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

Vector3 rotate(const Quaternion& q, const Vector3& v) {
  const Vector3 u{q[1], q[2], q[3]};
  const Vector3 t{2 * (u[1] * v[2] - u[2] * v[1]), 2 * (u[2] * v[0] - u[0] * v[2]), 2 * (u[0] * v[1] - u[1] * v[0])};
  return {v[0] + q[0] * t[0] + (u[1] * t[2] - u[2] * t[1]), v[1] + q[0] * t[1] + (u[2] * t[0] - u[0] * t[2]),
          v[2] + q[0] * t[2] + (u[0] * t[1] - u[1] * t[0])};
}

// Divides by the norm unless the norm is already 1 to rounding, so that a
// normalised vector read again is the same bits (the resolved scene must read
// back to itself).
template <std::size_t N>
void normalise(std::array<double, N>& v, double norm) {
  if (std::abs(norm - 1.0) <= 8.0 * std::numeric_limits<double>::epsilon()) return;
  for (double& x : v) x /= norm;
}

// Smallest dimension of a cross-section (side, width, diameter, or the
// polygon's smallest width over its edge directions).
double smallest_dimension(const Generator& g) {
  switch (g.cross_section) {
    case CrossSection::Square: return g.side;
    case CrossSection::Triangle: return g.side * std::sqrt(3.0) / 2.0;
    case CrossSection::Rectangle: return std::min(g.length, g.width);
    case CrossSection::Circle: return 2.0 * g.radius;
    case CrossSection::Polygon: {
      double width = std::numeric_limits<double>::infinity();
      const std::size_t n = g.vertices.size();
      for (std::size_t i = 0; i < n; ++i) {
        const Vector2& a = g.vertices[i];
        const Vector2& b = g.vertices[(i + 1) % n];
        const double ex = b[0] - a[0], ey = b[1] - a[1];
        const double len = std::hypot(ex, ey);
        if (len == 0.0) continue;
        double extent = 0.0;
        for (const auto& p : g.vertices) extent = std::max(extent, std::abs(ex * (p[1] - a[1]) - ey * (p[0] - a[0])) / len);
        width = std::min(width, extent);
      }
      return width;
    }
  }
  return 0.0;
}

void resolve_material(TableContext& c) {
  Material& m = c.scene.materials[c.index];
  if (!c.given.count("tangential_stiffness")) m.tangential_stiffness = 0.5 * m.normal_stiffness;
  if (m.restitution.has_value() == m.damping_ratio.has_value())
    c.diagnostics.error(c.place, c.path,
                        "give exactly one of 'restitution' (in (0, 1]) and 'damping_ratio' (in [0, 1)) for the "
                        "normal damping");
}

// A wall's schedule (segments in time order, one velocity of each kind
// given per segment) replaces its one motion: both at once is refused.
void resolve_schedule(TableContext& c, const Wall& w) {
  if (!w.schedule) {
    if (w.schedule_velocity || w.schedule_angular_velocity)
      c.diagnostics.error(c.place, c.path + (w.schedule_velocity ? ".schedule_velocity" : ".schedule_angular_velocity"),
                          "a segment velocity needs its segment: give schedule = [[start, stop], ...] (s), one "
                          "[start, stop] per velocity");
    return;
  }
  const std::vector<Vector2>& segments = *w.schedule;
  const bool single = w.velocity != Vector3{0.0, 0.0, 0.0} || w.angular_velocity != Vector3{0.0, 0.0, 0.0} ||
                      w.motion_start != 0.0 || w.motion_stop.has_value();
  if (single)
    c.diagnostics.error(c.place, c.path + ".schedule",
                        "give either a schedule or one motion (velocity, angular_velocity, motion_start, "
                        "motion_stop), not both: a one-segment schedule is [[motion_start, motion_stop]]");
  double previous = 0.0;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const double start = segments[k][0], stop = segments[k][1];
    if (!(start >= previous)) {
      c.diagnostics.error(c.place, c.path + ".schedule",
                          "segment " + std::to_string(k) + " starts at " + format_number(start) + " s, before " +
                              (k == 0 ? std::string("0 s") : "the end of segment " + std::to_string(k - 1) + " (" +
                                                                 format_number(previous) + " s)") +
                              ": segments are [start, stop] in time order and do not overlap");
      return;
    }
    if (!(stop > start)) {
      c.diagnostics.error(c.place, c.path + ".schedule",
                          "segment " + std::to_string(k) + " is [" + format_number(start) + ", " +
                              format_number(stop) + "] s: its stop must be after its start");
      return;
    }
    previous = stop;
  }
  if (!w.schedule_velocity && !w.schedule_angular_velocity)
    c.diagnostics.error(c.place, c.path + ".schedule",
                        "a schedule needs schedule_velocity or schedule_angular_velocity (or both), one entry per "
                        "segment");
  const std::pair<const char*, const std::optional<std::vector<Vector3>>*> lists[] = {
      {"schedule_velocity", &w.schedule_velocity}, {"schedule_angular_velocity", &w.schedule_angular_velocity}};
  for (const auto& [key, list] : lists)
    if (*list && (*list)->size() != segments.size())
      c.diagnostics.error(c.place, c.path + "." + key,
                          std::string(key) + " has " + std::to_string((*list)->size()) + " entries for " +
                              std::to_string(segments.size()) + " segments of schedule: give one per segment");
}

// A mesh wall: its triangles from `file` or from `vertices` and
// `triangles` (exactly one of the two forms), checked; the orientation
// normalised as a grain's; no motion.
void resolve_mesh_wall(TableContext& c) {
  Wall& w = c.scene.walls[c.index];
  const bool has_file = c.given.count("file") > 0, has_vertices = c.given.count("vertices") > 0,
             has_triangles = c.given.count("triangles") > 0;
  if (has_file == (has_vertices || has_triangles) || has_vertices != has_triangles) {
    c.diagnostics.error(c.place, c.path,
                        "a mesh wall needs exactly one of 'file' (an STL or OBJ mesh) and 'vertices' with "
                        "'triangles' (the triangles' vertex indices, from 0)");
    return;
  }
  if (has_file) {
    const Place place{c.scene.place_of(c.path + ".file"), 0};
    std::filesystem::path path(w.file);
    if (path.is_relative()) path = std::filesystem::path(c.scene.source).parent_path() / path;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      c.diagnostics.error(place, c.path + ".file",
                          "no mesh file \"" + path.string() + "\" (the path is relative to the scene file): give the "
                          "path of an STL or OBJ file, or the mesh's vertices and triangles");
      return;
    }
    try {
      const TriangleMesh mesh = read_triangle_mesh(path.string());
      w.vertices = mesh.vertices;
      w.triangles.clear();
      for (const auto& t : mesh.triangles) w.triangles.push_back({double(t[0]), double(t[1]), double(t[2])});
    } catch (const MeshFileError& error) {
      c.diagnostics.error(place, c.path + ".file",
                          std::string("cannot read the mesh: ") + error.what() +
                              ": correct or re-export the file (STL, ASCII or binary, or OBJ)");
      return;
    }
  }
  const std::string key = has_file ? c.path + ".file" : c.path + ".triangles";
  const Place place{c.scene.place_of(key), 0};
  for (std::size_t k = 0; k < w.triangles.size(); ++k) {
    const Vector3& t = w.triangles[k];
    for (double v : t)
      if (!(v >= 0.0) || v != std::floor(v) || !(v < static_cast<double>(w.vertices.size()))) {
        c.diagnostics.error(place, key,
                            "triangle " + std::to_string(k) + " names vertex " + format_real(v) +
                                ": a triangle is three whole vertex indices from 0 to " +
                                std::to_string(w.vertices.size()) + " - 1");
        return;
      }
    const Vector3& a = w.vertices[static_cast<std::size_t>(t[0])];
    const Vector3& b = w.vertices[static_cast<std::size_t>(t[1])];
    const Vector3& d = w.vertices[static_cast<std::size_t>(t[2])];
    const Vector3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, x{d[0] - a[0], d[1] - a[1], d[2] - a[2]};
    const Vector3 n{u[1] * x[2] - u[2] * x[1], u[2] * x[0] - u[0] * x[2], u[0] * x[1] - u[1] * x[0]};
    const double longest = std::max(norm3(u), norm3(x));
    if (!(norm3(n) > 1e-12 * longest * longest)) {
      c.diagnostics.error(place, key,
                          "impossible geometry: triangle " + std::to_string(k) +
                              " has no area (its vertices are collinear or coincide): remove it from the mesh");
      return;
    }
  }
  Quaternion& q = w.orientation;
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(std::abs(n - 1.0) <= 1e-3))
    c.diagnostics.error(c.place, c.path + ".orientation",
                        "the orientation must be a unit quaternion [w, x, y, z] (its norm is " + format_real(n) +
                            "; a norm within 1e-3 of 1 is normalised)");
  else
    normalise(q, n);
  resolve_schedule(c, w);
}

void resolve_wall(TableContext& c) {
  Wall& w = c.scene.walls[c.index];
  if (!c.given.count("name")) w.name = "wall" + std::to_string(c.index);
  if (!c.given.count("pivot")) w.pivot = w.point;
  if (w.type == WallType::Mesh) {
    resolve_mesh_wall(c);
    return;
  }
  const bool plane = w.type == WallType::Plane;
  Vector3& direction = plane ? w.normal : w.axis;
  const std::string key = plane ? "normal" : "axis";
  const double n = norm3(direction);
  if (!(n > 0.0) || !std::isfinite(n)) {
    c.diagnostics.error(c.place, c.path + "." + key, "the " + key + " must be a non-zero vector, for example [0, 0, 1]");
    return;
  }
  normalise(direction, n);
  resolve_schedule(c, w);
  if (w.motion_stop && !(*w.motion_stop > w.motion_start))
    c.diagnostics.error(c.place, c.path + ".motion_stop",
                        "motion_stop " + format_number(*w.motion_stop) + " s must be after motion_start " +
                            format_number(w.motion_start) + " s");
}

// A sphere bed whose lattice keeps every sphere apart from its neighbours
// and from the side walls, whatever the jitter draws.
void resolve_sphere_bed(TableContext& c, Generator& g) {
  if (g.side_walls && !c.given.count("wall_material")) g.wall_material = g.material;
  if (!(g.spacing >= 1.0 + 2.0 * g.jitter))
    c.diagnostics.error(c.place, c.path + ".spacing",
                        "impossible geometry: spacing " + format_real(g.spacing) + " must be at least 1 + 2 jitter = " +
                            format_real(1.0 + 2.0 * g.jitter) +
                            ", or two spheres (or a sphere and a side wall) can start overlapping: raise spacing or "
                            "lower jitter");
}

// A fill's region must hold grains, and exactly one of count and
// solid_fraction says how many.
void resolve_fill(TableContext& c, Generator& g) {
  if (g.count.has_value() == g.solid_fraction.has_value())
    c.diagnostics.error(c.place, c.path,
                        "give exactly one of 'count' (grains) and 'solid_fraction' (their solid volume / the region's "
                        "volume) for a fill");
  if (!(g.scale_min <= g.scale_max))
    c.diagnostics.error(Place{c.scene.place_of(c.path + ".scale_max"), 0}, c.path + ".scale_max",
                        "scale_max " + format_real(g.scale_max) + " is less than scale_min " +
                            format_real(g.scale_min) + ": give scale_min <= scale_max (equal for one size)");
  if (g.region == FillRegionKind::Box) {
    for (int a = 0; a < 3; ++a)
      if (!(g.hi[a] > g.lo[a])) {
        c.diagnostics.error(Place{c.scene.place_of(c.path + ".hi"), 0}, c.path + ".hi",
                            "the box must have hi > lo on every axis (axis " + std::to_string(a) + ": hi " +
                                format_real(g.hi[a]) + ", lo " + format_real(g.lo[a]) + ")");
        break;
      }
  } else if (!(g.z_range[1] > g.z_range[0])) {
    c.diagnostics.error(Place{c.scene.place_of(c.path + ".z_range"), 0}, c.path + ".z_range",
                        "z_range is [bottom, top] with top > bottom, got [" + format_real(g.z_range[0]) + ", " +
                            format_real(g.z_range[1]) + "]");
  }
}

void resolve_generator(TableContext& c) {
  Generator& g = c.scene.generators[c.index];
  const std::string type = to_string(g.type);
  if (!c.given.count("name")) g.name = c.index == 0 ? type : type + std::to_string(c.index);
  if (!c.given.count("seed")) g.seed = c.scene.simulation.seed + static_cast<std::int64_t>(c.index);
  if (g.type == GeneratorType::SphereBed) {
    if (!g.count)
      c.diagnostics.error(c.place, c.path + ".count",
                          "missing required key 'count' (an integer), needed where type is sphere_bed");
    resolve_sphere_bed(c, g);
    return;
  }
  if (g.type == GeneratorType::Fill) {
    resolve_fill(c, g);
    return;
  }
  if (!c.given.count("sphero_radius")) g.sphero_radius = 0.1 * g.cell_size;
  if (g.cross_section == CrossSection::Polygon && g.vertices.size() >= 3) {
    // Convex and counter-clockwise: every turn is to the left.
    const std::size_t n = g.vertices.size();
    for (std::size_t i = 0; i < n; ++i) {
      const Vector2& a = g.vertices[i];
      const Vector2& b = g.vertices[(i + 1) % n];
      const Vector2& d = g.vertices[(i + 2) % n];
      const double turn = (b[0] - a[0]) * (d[1] - b[1]) - (b[1] - a[1]) * (d[0] - b[0]);
      if (!(turn > 0.0)) {
        c.diagnostics.error(c.place, c.path + ".vertices",
                            "the polygon must be convex with its vertices counter-clockwise and distinct (vertex " +
                                std::to_string((i + 1) % n) + " is not a left turn)");
        return;
      }
    }
  }
  const double smallest = smallest_dimension(g);
  if (g.cell_size > 0.0 && !(2.0 * g.sphero_radius < g.cell_size))
    c.diagnostics.error(c.place, c.path + ".sphero_radius",
                        "impossible geometry: sphero_radius " + format_real(g.sphero_radius) +
                            " m must be less than cell_size / 2 = " + format_real(0.5 * g.cell_size) +
                            " m, or erosion leaves no cell (0.1 * cell_size is usual)");
  if (g.cell_size > 0.0 && smallest > 0.0 && !(g.cell_size < smallest))
    c.diagnostics.error(c.place, c.path + ".cell_size",
                        "impossible geometry: cell_size " + format_real(g.cell_size) +
                            " m must be smaller than the cross-section's smallest dimension " + format_real(smallest) +
                            " m");
  if (g.cell_size > 0.0 && g.height > 0.0 && !(g.cell_size < g.height))
    c.diagnostics.error(c.place, c.path + ".cell_size",
                        "impossible geometry: cell_size " + format_real(g.cell_size) +
                            " m must be smaller than the height " + format_real(g.height) + " m");
}

// Some four vertices must span a volume: a core is a solid, not a polygon.
void check_spans_a_volume(TableContext& c, const std::string& key, const std::vector<Vector3>& v) {
  if (v.size() < 4) return;  // the key's own count is checked where it is read
  double extent = 0.0;
  for (const auto& p : v)
    for (const auto& r : v) extent = std::max(extent, norm3({p[0] - r[0], p[1] - r[1], p[2] - r[2]}));
  double largest = 0.0;
  const std::size_t m = v.size();
  for (std::size_t a = 1; a < m && largest == 0.0; ++a)
    for (std::size_t b = a + 1; b < m; ++b)
      for (std::size_t d = b + 1; d < m; ++d) {
        const Vector3 e1{v[a][0] - v[0][0], v[a][1] - v[0][1], v[a][2] - v[0][2]};
        const Vector3 e2{v[b][0] - v[0][0], v[b][1] - v[0][1], v[b][2] - v[0][2]};
        const Vector3 e3{v[d][0] - v[0][0], v[d][1] - v[0][1], v[d][2] - v[0][2]};
        const double volume = std::abs(e1[0] * (e2[1] * e3[2] - e2[2] * e3[1]) -
                                       e1[1] * (e2[0] * e3[2] - e2[2] * e3[0]) +
                                       e1[2] * (e2[0] * e3[1] - e2[1] * e3[0]));
        largest = std::max(largest, volume);
      }
  if (!(largest > 1e-9 * extent * extent * extent))
    c.diagnostics.error(c.place, c.path + "." + key,
                        "impossible geometry: the vertices are coplanar (or coincide); a polyhedron needs at least 4 "
                        "vertices that span a volume");
}

void resolve_grain(TableContext& c) {
  ExplicitGrain& grain = c.scene.grains[c.index];
  Quaternion& q = grain.orientation;
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(std::abs(n - 1.0) <= 1e-3)) {
    c.diagnostics.error(c.place, c.path + ".orientation",
                        "the orientation must be a unit quaternion [w, x, y, z] (its norm is " + format_real(n) +
                            "; a norm within 1e-3 of 1 is normalised)");
  } else {
    normalise(q, n);
  }
  if (grain.shape == GrainShapeKind::Box) {
    const double smallest = std::min({grain.size[0], grain.size[1], grain.size[2]});
    if (smallest > 0.0 && !(2.0 * grain.sphero_radius < smallest))
      c.diagnostics.error(c.place, c.path + ".sphero_radius",
                          "impossible geometry: sphero_radius " + format_real(grain.sphero_radius) +
                              " m must be less than half the smallest box size " + format_real(0.5 * smallest) + " m");
  }
  if (grain.shape == GrainShapeKind::Polyhedron) check_spans_a_volume(c, "vertices", grain.vertices);
}

// A shape given by a mesh file takes the mesh's vertices, so that what
// follows (and the resolved scene) sees one form; the path is relative to
// the scene file.
void resolve_shape(TableContext& c) {
  NamedShape& shape = c.scene.shapes[c.index];
  const bool has_file = c.given.count("file") > 0, has_vertices = c.given.count("vertices") > 0;
  if (has_file == has_vertices) {
    c.diagnostics.error(c.place, c.path,
                        "give exactly one of 'vertices' (the core's vertices, m) and 'file' (an STL or OBJ mesh whose "
                        "convex hull is the core)");
    return;
  }
  if (has_file) {
    const Place place{c.scene.place_of(c.path + ".file"), 0};
    std::filesystem::path path(shape.file);
    if (path.is_relative()) path = std::filesystem::path(c.scene.source).parent_path() / path;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
      c.diagnostics.error(place, c.path + ".file",
                          "no mesh file \"" + path.string() + "\" (the path is relative to the scene file): give the "
                          "path of an STL or OBJ file, or the core's vertices");
      return;
    }
    try {
      const TriangleMesh mesh = read_triangle_mesh(path.string());
      shape.vertices = mesh.vertices;
    } catch (const MeshFileError& error) {
      c.diagnostics.error(place, c.path + ".file",
                          std::string("cannot read the mesh: ") + error.what() +
                              ": correct or re-export the file (STL, ASCII or binary, or OBJ)");
      return;
    }
    if (shape.vertices.size() < 4) {
      c.diagnostics.error(place, c.path + ".file",
                          "impossible geometry: the mesh has " + std::to_string(shape.vertices.size()) +
                              " vertices; a polyhedron needs at least 4 that span a volume");
      return;
    }
  }
  check_spans_a_volume(c, has_file ? "file" : "vertices", shape.vertices);
}

void resolve_output(TableContext& c) {
  OutputSettings& o = c.scene.output;
  if (!c.given.count("series_interval")) o.series_interval = 0.1 * o.frame_interval;
  if (std::find(o.fields.begin(), o.fields.end(), "position") == o.fields.end())
    c.diagnostics.error(c.place, "output.fields", "must include \"position\" (the XDMF view and the analysis need it)");
  std::set<std::string> seen;
  for (const auto& f : o.fields)
    if (!seen.insert(f).second) c.diagnostics.error(c.place, "output.fields", "\"" + f + "\" is listed twice");
}

std::vector<TableSpec> build_tables() {
  std::vector<TableSpec> tables;

  {
    TableSpec t;
    t.name = "simulation";
    t.description = "Time stepping and the end of the run.";
    Value autodt;
    autodt.is_auto = true;
    Key dt = field(simulation_at, &SimulationSettings::safety_factor, ValueKind::RealOrAuto, "dt",
                   "Time step. \"auto\": safety_factor * sqrt(m / Kn_max), m the lightest grain (or the mass dt_mass "
                   "names), Kn_max the stiffest material. An explicit value above 0.3 * sqrt(m_min / Kn_max), m_min "
                   "the lightest grain, is refused as unsafe.");
    dt.spec.set = [](Scene& s, std::size_t, const Value& v) {
      s.simulation.dt = v.is_auto ? std::nullopt : std::optional<double>(v.real);
    };
    dt.spec.get = [](const Scene& s, std::size_t) -> std::optional<Value> {
      Value v;
      v.is_auto = !s.simulation.dt.has_value();
      v.real = s.simulation.dt.value_or(0.0);
      return v;
    };
    t.keys.push_back(dt.unit("s").by_default(autodt).positive());
    t.keys.push_back(field(simulation_at, &SimulationSettings::safety_factor, ValueKind::Real, "safety_factor",
                           "Fraction of sqrt(m / Kn_max) used as the automatic time step (the paper's engine "
                           "used 0.035).")
                         .unit("-")
                         .by_default(make(0.05))
                         .range(0.0, 0.3, false, true));
    t.keys.push_back(enum_field(simulation_at, &SimulationSettings::dt_mass,
                                {{"lightest", TimeStepMass::Lightest},
                                 {"mean", TimeStepMass::Mean},
                                 {"percentile", TimeStepMass::Percentile}},
                                "dt_mass",
                                "The grain mass m of the automatic time step safety_factor * sqrt(m / Kn_max): the "
                                "lightest grain (a Voronoi sliver in a column), the mean, or a percentile of the "
                                "masses (dt_mass_percentile). Whatever the rule, dt stays below the explicit "
                                "scheme's limit for the lightest grain.")
                         .by_default(make(std::string("lightest"))));
    t.keys.push_back(field(simulation_at, &SimulationSettings::dt_mass_percentile, ValueKind::Real,
                           "dt_mass_percentile",
                           "Percentile of the grain masses the automatic time step takes with dt_mass = "
                           "\"percentile\" (nearest rank: 5 is the mass that 5 % of the grains are at or below).")
                         .unit("%")
                         .by_default(make(5.0))
                         .range(0.0, 100.0, false, true)
                         .when("dt_mass", {"percentile"}));
    t.keys.push_back(enum_field(simulation_at, &SimulationSettings::end,
                                {{"duration", EndCondition::Duration}, {"rest", EndCondition::Rest}}, "end",
                                "What ends the run: a fixed simulated duration, or rest (kinetic energy below a "
                                "fraction of its peak).")
                         .by_default(make(std::string("duration"))));
    t.keys.push_back(field(simulation_at, &SimulationSettings::duration, ValueKind::Real, "duration",
                           "Simulated time of the run.")
                         .unit("s")
                         .positive()
                         .when("end", {"duration"}));
    t.keys.push_back(field(simulation_at, &SimulationSettings::rest_kinetic_energy_ratio, ValueKind::Real,
                           "rest_kinetic_energy_ratio",
                           "The run is at rest when the kinetic energy falls below this fraction of its peak.")
                         .unit("-")
                         .by_default(make(1e-6))
                         .range(0.0, 1.0, false, false)
                         .when("end", {"rest"}));
    t.keys.push_back(field(simulation_at, &SimulationSettings::max_duration, ValueKind::Real, "max_duration",
                           "A run until rest stops here at the latest (and says it did not come to rest).")
                         .unit("s")
                         .by_default(make(10.0))
                         .positive()
                         .when("end", {"rest"}));
    t.keys.push_back(field(simulation_at, &SimulationSettings::seed, ValueKind::Integer, "seed",
                           "Seed of every random choice of the scene (generators derive theirs from it).")
                         .unit("-")
                         .by_default(make(std::int64_t{1}))
                         .range(0.0, 9.2e18, true, true));
    t.keys.push_back(optional_real(simulation_at, &SimulationSettings::skin, "skin",
                                   "Pair list margin: pairs closer than their bounding radii plus this are listed; "
                                   "the list is rebuilt when a grain has moved more than half of it.")
                         .unit("m")
                         .derived("spheres only: 0.1 x the largest grain's bounding diameter; with polyhedra: 0.1 x "
                                  "the largest bounding radius (written out when the scene is built)")
                         .positive());
    t.keys.push_back(optional_integer(simulation_at, &SimulationSettings::pairs_per_grain, "pairs_per_grain",
                                      "Candidate pair (and contact history) slots per grain the run starts with; a "
                                      "rebuild that needs more grows the buffers to a quarter more than it needs, "
                                      "which changes no result, only memory.")
                         .unit("-")
                         .derived("8 for spheres only, 16 with polyhedra (written out when the scene is built)")
                         .range(1.0, 4096.0, true, true));
    t.keys.push_back(field(simulation_at, &SimulationSettings::feature_pairs_per_grain, ValueKind::Integer,
                           "feature_pairs_per_grain",
                           "Listed feature pair slots per grain the run starts with, for sphero-polyhedra (a fresh "
                           "Voronoi packing of the paper's 2 mm cells lists about 930 to 1040, hence 1400 in "
                           "configs/paper); a listing that needs more grows the buffers to a quarter more than it "
                           "needs, which changes no result, only memory.")
                         .unit("-")
                         .by_default(make(std::int64_t{1000}))
                         .range(1.0, 1e6, true, true));
    t.keys.push_back(field(simulation_at, &SimulationSettings::energy_bookkeeping, ValueKind::Boolean,
                           "energy_bookkeeping",
                           "Whether the step records what damping and friction dissipate (the series' "
                           "dissipated_damping and dissipated_friction, which close the energy balance); off, "
                           "those columns hold NaN and the step is compiled without the records "
                           "(bench/README.md, the effects' costs).")
                         .by_default(make(true)));
    tables.push_back(std::move(t));
  }
  {
    TableSpec t;
    t.name = "domain";
    t.description =
        "Box every grain centre must stay inside (the contact search's cell grid covers it); a grain leaving it stops "
        "the run with an error. Without lo and hi it is sized from the initial grains: their bounding box grown "
        "sideways by twice its height plus its width, upwards by its height, downwards by a tenth of it. Along a "
        "periodic axis the box repeats instead (docs/periodic_boundaries.md).";
    t.resolve = [](TableContext& c) {
      const DomainSettings& d = c.scene.domain;
      for (std::size_t a = 0; a < d.periodic.size(); ++a)
        for (std::size_t b = 0; b < a; ++b)
          if (d.periodic[a] == d.periodic[b])
            c.diagnostics.error(c.place, "domain.periodic", "names the axis \"" + d.periodic[a] + "\" twice");
      if (!d.periodic.empty() && !d.lo)
        c.diagnostics.error(c.place, "domain.periodic",
                            "needs domain.lo and domain.hi: the period along each periodic axis is hi - lo");
      if (d.lo.has_value() != d.hi.has_value()) {
        c.diagnostics.error(c.place, "domain", "give both lo and hi, or neither (then it is sized from the grains)");
      } else if (d.lo) {
        for (int a = 0; a < 3; ++a)
          if (!((*d.hi)[a] > (*d.lo)[a]))
            c.diagnostics.error(c.place, "domain.hi", "must exceed domain.lo on every axis");
      }
    };
    t.keys.push_back(optional_vector3(domain_at, &DomainSettings::lo, "lo", "Lower corner.")
                         .unit("m")
                         .derived("from the initial grains (written out when the scene is built)"));
    t.keys.push_back(optional_vector3(domain_at, &DomainSettings::hi, "hi", "Upper corner.")
                         .unit("m")
                         .derived("from the initial grains (written out when the scene is built)"));
    t.keys.push_back(field(domain_at, &DomainSettings::periodic, ValueKind::StringList, "periodic",
                           "Axes along which the domain repeats with period hi - lo: a grain leaving through hi "
                           "comes back through lo, and grains touch across the boundary. Needs lo and hi; each "
                           "period must be at least 3 x (the largest bounding diameter plus the skin); walls must "
                           "repeat too (a plane's normal perpendicular to every periodic axis, a cylinder infinite "
                           "along the one periodic axis). Stored positions are wrapped into the box.")
                         .by_default(make(std::vector<std::string>{}))
                         .choices({"x", "y", "z"}));
    tables.push_back(std::move(t));
  }
  {
    TableSpec t = array_table("materials", &Scene::materials,
                              "Contact materials. A pair of grains uses the two stiffnesses in series and the larger "
                              "friction; a grain against a wall uses the wall's friction (docs/contact_model.md, Materials).");
    t.resolve = resolve_material;
    t.keys.push_back(field(material_at, &Material::name, ValueKind::String, "name",
                           "Name that walls, generators and grains refer to."));
    t.keys.push_back(
        field(material_at, &Material::density, ValueKind::Real, "density", "Density of the solid.").unit("kg/m^3").positive());
    t.keys.push_back(field(material_at, &Material::normal_stiffness, ValueKind::Real, "normal_stiffness",
                           "Normal spring stiffness Kn of one contact.")
                         .unit("N/m")
                         .positive());
    t.keys.push_back(field(material_at, &Material::tangential_stiffness, ValueKind::Real, "tangential_stiffness",
                           "Tangential spring stiffness Kt of one contact.")
                         .unit("N/m")
                         .derived("normal_stiffness / 2")
                         .non_negative());
    t.keys.push_back(optional_real(material_at, &Material::restitution, "restitution",
                                   "Normal coefficient of restitution e of a linear spring-dashpot.")
                         .unit("-")
                         .optional("none: give exactly one of restitution, damping_ratio")
                         .range(0.0, 1.0, false, true));
    t.keys.push_back(optional_real(material_at, &Material::damping_ratio, "damping_ratio",
                                   "Normal damping ratio zeta (e = exp(-pi zeta / sqrt(1 - zeta^2))).")
                         .unit("-")
                         .optional("none: give exactly one of restitution, damping_ratio")
                         .range(0.0, 1.0, true, false));
    t.keys.push_back(field(material_at, &Material::friction, ValueKind::Real, "friction",
                           "Coulomb friction coefficient mu.")
                         .unit("-")
                         .non_negative());
    tables.push_back(std::move(t));
  }
  {
    TableSpec t = array_table("walls", &Scene::walls,
                              "Rigid walls (docs/contact_model.md, Walls): an infinite plane (grains on the side "
                              "the normal points to), a cylinder (grains inside it or, spheres only, outside) or a "
                              "triangle mesh touched from either side (docs/mesh_walls.md), "
                              "still or moving as prescribed: still until motion_start, then at velocity and "
                              "angular_velocity about pivot (which travels with the wall), still again from "
                              "motion_stop on; or through the segments of a schedule in turn.");
    t.resolve = resolve_wall;
    t.keys.push_back(field(wall_at, &Wall::name, ValueKind::String, "name", "Name of the wall.").derived("\"wall<index>\""));
    t.keys.push_back(enum_field(wall_at, &Wall::type,
                                {{"plane", WallType::Plane}, {"cylinder", WallType::Cylinder}, {"mesh", WallType::Mesh}},
                                "type", "Kind of wall; the keys of the other kind are refused.")
                         .by_default(make(std::string("plane"))));
    t.keys.push_back(field(wall_at, &Wall::point, ValueKind::Vector3, "point",
                           "A point of the plane; of a cylinder, a point of its axis (a finite cylinder's first end); "
                           "of a mesh, where its origin is placed (and the point its load's torque is about).")
                         .unit("m")
                         .by_default(vec({0.0, 0.0, 0.0})));
    t.keys.push_back(field(wall_at, &Wall::normal, ValueKind::Vector3, "normal",
                           "Normal of the plane, towards the grains (normalised when read).")
                         .unit("-")
                         .by_default(vec({0.0, 0.0, 1.0}))
                         .when("type", {"plane"}));
    t.keys.push_back(field(wall_at, &Wall::axis, ValueKind::Vector3, "axis",
                           "Direction of the cylinder's axis (normalised when read); a finite cylinder runs from "
                           "point along it.")
                         .unit("-")
                         .by_default(vec({0.0, 0.0, 1.0}))
                         .when("type", {"cylinder"}));
    t.keys.push_back(field(wall_at, &Wall::radius, ValueKind::Real, "radius", "Radius of the cylinder.")
                         .unit("m")
                         .positive()
                         .when("type", {"cylinder"}));
    t.keys.push_back(field(wall_at, &Wall::length, ValueKind::Real, "length",
                           "Length of the cylinder along its axis from point; 0 is infinite. A finite cylinder is "
                           "open: its ends and rims touch nothing.")
                         .unit("m")
                         .non_negative()
                         .by_default(make(0.0))
                         .when("type", {"cylinder"}));
    t.keys.push_back(field(wall_at, &Wall::inside, ValueKind::Boolean, "inside",
                           "Whether the grains are inside the cylinder (a drum, a tube) or outside it (a pillar; "
                           "spheres only).")
                         .by_default(make(true))
                         .when("type", {"cylinder"}));
    Key mesh_file = field(wall_at, &Wall::file, ValueKind::String, "file",
                          "STL (ASCII or binary) or OBJ mesh of the wall's triangles, its path relative to the scene "
                          "file. Read with the scene; the resolved scene states vertices and triangles instead.");
    mesh_file.spec.get = [](const Scene&, std::size_t) -> std::optional<Value> { return std::nullopt; };
    t.keys.push_back(mesh_file.optional("none: give exactly one of file, vertices with triangles").when("type", {"mesh"}));
    t.keys.push_back(field(wall_at, &Wall::vertices, ValueKind::Vector3List, "vertices",
                           "The mesh's vertices, in m once multiplied by scale, in the mesh's frame (placed by point "
                           "and orientation). A mesh read from file is written with its vertices here in the "
                           "resolved scene.")
                         .unit("m")
                         .optional("none: give exactly one of file, vertices with triangles")
                         .at_least(3)
                         .when("type", {"mesh"}));
    t.keys.push_back(field(wall_at, &Wall::triangles, ValueKind::Vector3List, "triangles",
                           "The mesh's triangles, each three vertex indices from 0 (either winding: a mesh is touched "
                           "from both sides).")
                         .unit("-")
                         .optional("none: give exactly one of file, vertices with triangles")
                         .at_least(1)
                         .when("type", {"mesh"}));
    t.keys.push_back(field(wall_at, &Wall::scale, ValueKind::Real, "scale",
                           "Factor on the mesh's vertex coordinates (0.001 for a mesh in mm); the sphero-radius is not "
                           "scaled.")
                         .unit("-")
                         .by_default(make(1.0))
                         .positive()
                         .when("type", {"mesh"}));
    t.keys.push_back(field(wall_at, &Wall::orientation, ValueKind::Quaternion, "orientation",
                           "Orientation of the mesh as a unit quaternion [w, x, y, z] (normalised when read): a vertex "
                           "v lands at point + R (scale v).")
                         .unit("-")
                         .by_default(vec({1.0, 0.0, 0.0, 0.0}))
                         .when("type", {"mesh"}));
    t.keys.push_back(field(wall_at, &Wall::sphero_radius, ValueKind::Real, "sphero_radius",
                           "Sphero-radius of every triangle: a triangle is its flat core dilated by it. Small against "
                           "the grains is fine (the grains' own sphero-radius carries the contact); it must be > 0.")
                         .unit("m")
                         .positive()
                         .when("type", {"mesh"}));
    t.keys.push_back(field(wall_at, &Wall::velocity, ValueKind::Vector3, "velocity",
                           "Velocity of the wall while it moves.")
                         .unit("m/s")
                         .by_default(vec({0.0, 0.0, 0.0})));
    t.keys.push_back(field(wall_at, &Wall::angular_velocity, ValueKind::Vector3, "angular_velocity",
                           "Angular velocity of the wall while it moves, about pivot.")
                         .unit("rad/s")
                         .by_default(vec({0.0, 0.0, 0.0})));
    t.keys.push_back(field(wall_at, &Wall::pivot, ValueKind::Vector3, "pivot",
                           "A point of the rotation axis at motion_start (with a schedule: at its first segment's "
                           "start); it travels with the wall.")
                         .unit("m")
                         .derived("the wall's point"));
    t.keys.push_back(field(wall_at, &Wall::motion_start, ValueKind::Real, "motion_start",
                           "Time the wall starts to move; still before.")
                         .unit("s")
                         .non_negative()
                         .by_default(make(0.0)));
    t.keys.push_back(optional_real(wall_at, &Wall::motion_stop, "motion_stop",
                                   "Time the wall stops; still from then on.")
                         .unit("s")
                         .positive()
                         .optional("none: it moves to the end of the run"));
    t.keys.push_back(field(wall_at, &Wall::schedule, ValueKind::Vector2List, "schedule",
                           "Segments [start, stop] of a prescribed motion in turn, in time order: during segment k "
                           "the wall moves at schedule_velocity[k] and schedule_angular_velocity[k] about pivot "
                           "(which travels with it), still between segments and after the last. Replaces velocity, "
                           "angular_velocity, motion_start and motion_stop.")
                         .unit("s")
                         .optional("none: the one motion of velocity and angular_velocity")
                         .at_least(1));
    t.keys.push_back(field(wall_at, &Wall::schedule_velocity, ValueKind::Vector3List, "schedule_velocity",
                           "Velocity of the wall during each segment of schedule.")
                         .unit("m/s")
                         .optional("none: zero in every segment"));
    t.keys.push_back(field(wall_at, &Wall::schedule_angular_velocity, ValueKind::Vector3List,
                           "schedule_angular_velocity",
                           "Angular velocity of the wall during each segment of schedule, about pivot.")
                         .unit("rad/s")
                         .optional("none: zero in every segment"));
    t.keys.push_back(field(wall_at, &Wall::material, ValueKind::String, "material", "Name of the wall's material."));
    tables.push_back(std::move(t));
  }
  {
    TableSpec t = array_table("shapes", &Scene::shapes,
                              "Grain shapes of any convex core, named by grains (shape = \"named\") and fill "
                              "generators. The core is the convex hull of the vertices, given as a list or read from "
                              "an STL (ASCII or binary) or OBJ mesh file, scaled by scale; the grain is the core "
                              "dilated by sphero_radius. Mass properties are exact (core/mass_properties.hpp).");
    t.resolve = resolve_shape;
    t.keys.push_back(field(shape_at, &NamedShape::name, ValueKind::String, "name",
                           "Name that grains (shape_name) and fill generators (shape) refer to."));
    t.keys.push_back(field(shape_at, &NamedShape::vertices, ValueKind::Vector3List, "vertices",
                           "Core vertices (their convex hull is the core), in m once multiplied by scale, in the "
                           "shape's frame: the origin a grain's position places. A shape read from file is written "
                           "with its mesh's vertices here in the resolved scene.")
                         .unit("m")
                         .optional("none: give exactly one of vertices, file")
                         .at_least(4));
    Key file = field(shape_at, &NamedShape::file, ValueKind::String, "file",
                     "STL (ASCII or binary) or OBJ mesh, its path relative to the scene file; the convex hull of "
                     "its vertices is the core. Read with the scene; the resolved scene states the vertices instead.");
    file.spec.get = [](const Scene&, std::size_t) -> std::optional<Value> { return std::nullopt; };
    t.keys.push_back(file.optional("none: give exactly one of vertices, file"));
    t.keys.push_back(field(shape_at, &NamedShape::scale, ValueKind::Real, "scale",
                           "Factor on the vertex coordinates (0.001 for a mesh in mm); the sphero-radius is not scaled.")
                         .unit("-")
                         .by_default(make(1.0))
                         .positive());
    t.keys.push_back(field(shape_at, &NamedShape::sphero_radius, ValueKind::Real, "sphero_radius",
                           "Sphero-radius r: the core dilated by r is the grain.")
                         .unit("m")
                         .positive());
    tables.push_back(std::move(t));
  }
  {
    TableSpec t = array_table("generators", &Scene::generators,
                              "Grain generators. A column (type = \"column\"): Voronoi cells of random seed points "
                              "in a vertical prism standing on z = base_z, each eroded and dilated by the "
                              "sphero-radius, a random fraction removed (docs/runout_analysis.md, the column scene). "
                              "A sphere bed (type = \"sphere_bed\"): count equal spheres at rest on a jittered "
                              "simple-cubic lattice of across x across sites a layer, filled from the lowest layer "
                              "up; it spans x and y in [0, across x spacing x diameter] and stands on z = 0 (the "
                              "lowest spheres start (spacing - 1) x diameter above it), with side_walls inside four "
                              "walls there. It is poured: the base is a wall the scene gives (core/sphere_bed.hpp, "
                              "the bed of bench/sphere_bed_bench.cpp). A fill (type = \"fill\"): grains of a named "
                              "shape at rest in a box or a vertical cylinder, random orientations uniform on SO(3), "
                              "placed one by one at uniform random places where the grain's bounding sphere is "
                              "inside the region and overlaps no other's (random sequential placement, "
                              "core/random_placement.hpp): it reaches well below a jammed packing (equal spheres: "
                              "under 38 % of the region in bounding spheres), and a grain that finds no free place "
                              "in 1000 tries stops the scene with an error. Dense packings come from letting a fill "
                              "fall. A fill avoids its own grains and those of the generators before it (several fills "
                              "of one region mix shapes), not explicit grains: keep those out of its region (cores "
                              "overlapping at the start are refused when the run starts).");
    t.resolve = resolve_generator;
    t.keys.push_back(enum_field(generator_at, &Generator::type,
                                {{"column", GeneratorType::Column},
                                 {"sphere_bed", GeneratorType::SphereBed},
                                 {"fill", GeneratorType::Fill}},
                                "type",
                                "Kind of generator; the keys of the other kind are refused."));
    t.keys.push_back(field(generator_at, &Generator::name, ValueKind::String, "name",
                           "Name of the generator (for --set generators.NAME.key=value).")
                         .derived("the type (\"column\", \"sphere_bed\", \"fill\") for the first generator, the "
                                  "type and the index for the others (\"column1\")"));
    t.keys.push_back(enum_field(generator_at, &Generator::cross_section,
                                {{"square", CrossSection::Square},
                                 {"triangle", CrossSection::Triangle},
                                 {"rectangle", CrossSection::Rectangle},
                                 {"circle", CrossSection::Circle},
                                 {"polygon", CrossSection::Polygon}},
                                "cross_section", "Shape of the column's horizontal cross-section.")
                         .when("type", {"column"}));
    t.keys.push_back(field(generator_at, &Generator::side, ValueKind::Real, "side",
                           "Side of the square (edges along x and y), or of the equilateral triangle (one edge along x, the opposite vertex towards +y).")
                         .unit("m")
                         .positive()
                         .when("cross_section", {"square", "triangle"}));
    t.keys.push_back(field(generator_at, &Generator::length, ValueKind::Real, "length",
                           "Length of the rectangle, along x.")
                         .unit("m")
                         .positive()
                         .when("cross_section", {"rectangle"}));
    t.keys.push_back(field(generator_at, &Generator::width, ValueKind::Real, "width",
                           "Width of the rectangle, along y.")
                         .unit("m")
                         .positive()
                         .when("cross_section", {"rectangle"}));
    t.keys.push_back(field(generator_at, &Generator::radius, ValueKind::Real, "radius", "Radius of the circle.")
                         .unit("m")
                         .positive()
                         .when("cross_section", {"circle"}));
    t.keys.push_back(field(generator_at, &Generator::vertices, ValueKind::Vector2List, "vertices",
                           "Vertices of a convex polygon, counter-clockwise; the polygon is moved so that its centroid lies on center.")
                         .unit("m")
                         .at_least(3)
                         .when("cross_section", {"polygon"}));
    t.keys.push_back(field(generator_at, &Generator::center, ValueKind::Vector2, "center",
                           "Column axis (the cross-section's centroid) in the x-y plane.")
                         .unit("m")
                         .by_default(vec({0.0, 0.0}))
                         .when("type", {"column"}));
    t.keys.push_back(field(generator_at, &Generator::base_z, ValueKind::Real, "base_z",
                           "Height of the column's bottom.")
                         .unit("m")
                         .by_default(make(0.0))
                         .when("type", {"column"}));
    t.keys.push_back(field(generator_at, &Generator::height, ValueKind::Real, "height", "Height H of the column.")
                         .unit("m")
                         .positive()
                         .when("type", {"column"}));
    t.keys.push_back(field(generator_at, &Generator::cell_size, ValueKind::Real, "cell_size",
                           "Mean Voronoi cell size d (cube root of the mean cell volume).")
                         .unit("m")
                         .positive()
                         .when("type", {"column"}));
    t.keys.push_back(field(generator_at, &Generator::sphero_radius, ValueKind::Real, "sphero_radius",
                           "Sphero-radius r of the grains (less than cell_size / 2).")
                         .unit("m")
                         .derived("0.1 * cell_size")
                         .positive()
                         .when("type", {"column"}));
    t.keys.push_back(field(generator_at, &Generator::removal_fraction, ValueKind::Real, "removal_fraction",
                           "Fraction of the cells removed at random.")
                         .unit("-")
                         .by_default(make(0.2))
                         .range(0.0, 1.0, true, false)
                         .when("type", {"column"}));
    t.keys.push_back(field(generator_at, &Generator::count, ValueKind::Integer, "count",
                           "Number of spheres (sphere_bed), or of grains (fill).")
                         .unit("-")
                         .optional("none: required for a sphere_bed; a fill gives count or solid_fraction")
                         .range(1.0, 2147483647.0, true, true)
                         .when("type", {"sphere_bed", "fill"}));
    t.keys.push_back(field(generator_at, &Generator::diameter, ValueKind::Real, "diameter", "Diameter of the spheres.")
                         .unit("m")
                         .positive()
                         .when("type", {"sphere_bed"}));
    t.keys.push_back(field(generator_at, &Generator::across, ValueKind::Integer, "across",
                           "Lattice sites along x and along y: a layer holds across x across spheres.")
                         .unit("-")
                         .range(1.0, 1e6, true, true)
                         .when("type", {"sphere_bed"}));
    t.keys.push_back(field(generator_at, &Generator::spacing, ValueKind::Real, "spacing",
                           "Lattice spacing as a multiple of the diameter; at least 1 + 2 jitter, so that no two "
                           "spheres start overlapping.")
                         .unit("-")
                         .by_default(make(1.1))
                         .range(1.0, std::numeric_limits<double>::infinity(), true, true)
                         .when("type", {"sphere_bed"}));
    t.keys.push_back(field(generator_at, &Generator::jitter, ValueKind::Real, "jitter",
                           "Largest random offset of a sphere from its lattice site, per axis, as a multiple of the "
                           "diameter.")
                         .unit("-")
                         .by_default(make(0.05))
                         .non_negative()
                         .when("type", {"sphere_bed"}));
    t.keys.push_back(field(generator_at, &Generator::side_walls, ValueKind::Boolean, "side_walls",
                           "Whether the bed stands inside four walls facing it at x = 0 and y = 0 and at x and y = "
                           "across x spacing x diameter (the generator adds them; the base is a wall the scene gives).")
                         .by_default(make(true))
                         .when("type", {"sphere_bed"}));
    t.keys.push_back(field(generator_at, &Generator::wall_material, ValueKind::String, "wall_material",
                           "Name of the side walls' material.")
                         .derived("material")
                         .when("side_walls", {"true"}));
    t.keys.push_back(field(generator_at, &Generator::shape, ValueKind::String, "shape",
                           "Name of the [[shapes]] entry every grain of the fill takes.")
                         .when("type", {"fill"}));
    t.keys.push_back(enum_field(generator_at, &Generator::region,
                                {{"box", FillRegionKind::Box}, {"cylinder", FillRegionKind::Cylinder}}, "region",
                                "Region the fill puts its grains in, each wholly inside: an axis-aligned box, or a "
                                "vertical cylinder.")
                         .when("type", {"fill"}));
    t.keys.push_back(field(generator_at, &Generator::lo, ValueKind::Vector3, "lo", "Lower corner of the box.")
                         .unit("m")
                         .when("region", {"box"}));
    t.keys.push_back(field(generator_at, &Generator::hi, ValueKind::Vector3, "hi", "Upper corner of the box.")
                         .unit("m")
                         .when("region", {"box"}));
    t.keys.push_back(field(generator_at, &Generator::axis, ValueKind::Vector2, "axis",
                           "Where the cylinder's vertical axis crosses the x-y plane.")
                         .unit("m")
                         .when("region", {"cylinder"}));
    t.keys.push_back(field(generator_at, &Generator::cylinder_radius, ValueKind::Real, "cylinder_radius",
                           "Radius of the cylinder.")
                         .unit("m")
                         .positive()
                         .when("region", {"cylinder"}));
    t.keys.push_back(field(generator_at, &Generator::z_range, ValueKind::Vector2, "z_range",
                           "Bottom and top of the cylinder, [z_bottom, z_top].")
                         .unit("m")
                         .when("region", {"cylinder"}));
    t.keys.push_back(optional_real(generator_at, &Generator::solid_fraction, "solid_fraction",
                                   "Solid volume of the grains over the region's volume: grains are added until "
                                   "their volume reaches it (random placement reaches far less than a jammed "
                                   "packing: see the table's text).")
                         .unit("-")
                         .optional("none: give count or solid_fraction")
                         .range(0.0, 1.0, false, false)
                         .when("type", {"fill"}));
    t.keys.push_back(field(generator_at, &Generator::scale_min, ValueKind::Real, "scale_min",
                           "Each grain is its shape scaled about its centre (rounding included) by s uniform in "
                           "[scale_min, scale_max]; equal bounds give one size.")
                         .unit("-")
                         .by_default(make(1.0))
                         .positive()
                         .when("type", {"fill"}));
    t.keys.push_back(field(generator_at, &Generator::scale_max, ValueKind::Real, "scale_max",
                           "Upper bound of the scale s (see scale_min).")
                         .unit("-")
                         .by_default(make(1.0))
                         .positive()
                         .when("type", {"fill"}));
    t.keys.push_back(field(generator_at, &Generator::material, ValueKind::String, "material",
                           "Name of the grains' material."));
    t.keys.push_back(field(generator_at, &Generator::seed, ValueKind::Integer, "seed",
                           "Seed of the column's seed points and removal, of the bed's offsets, or of the fill's "
                           "sizes, orientations and places.")
                         .unit("-")
                         .derived("simulation.seed + index of the generator")
                         .range(0.0, 9.2e18, true, true));
    tables.push_back(std::move(t));
  }
  {
    TableSpec t = array_table("grains", &Scene::grains, "Grains placed one by one.");
    t.resolve = resolve_grain;
    t.keys.push_back(enum_field(grain_at, &ExplicitGrain::shape,
                                {{"sphere", GrainShapeKind::Sphere},
                                 {"box", GrainShapeKind::Box},
                                 {"polyhedron", GrainShapeKind::Polyhedron},
                                 {"named", GrainShapeKind::Named}},
                                "shape", "Shape of the grain; \"named\": a shape of [[shapes]], by shape_name."));
    t.keys.push_back(field(grain_at, &ExplicitGrain::radius, ValueKind::Real, "radius", "Radius of the sphere.")
                         .unit("m")
                         .positive()
                         .when("shape", {"sphere"}));
    t.keys.push_back(field(grain_at, &ExplicitGrain::size, ValueKind::Vector3, "size",
                           "Outer edge lengths of the rounded box, rounding included (along the body axes).")
                         .unit("m")
                         .positive()
                         .when("shape", {"box"}));
    t.keys.push_back(field(grain_at, &ExplicitGrain::vertices, ValueKind::Vector3List, "vertices",
                           "Core vertices (their convex hull is the core), in a frame whose origin is `position`.")
                         .unit("m")
                         .at_least(4)
                         .when("shape", {"polyhedron"}));
    t.keys.push_back(field(grain_at, &ExplicitGrain::sphero_radius, ValueKind::Real, "sphero_radius",
                           "Sphero-radius r: the core dilated by r is the grain.")
                         .unit("m")
                         .positive()
                         .when("shape", {"box", "polyhedron"}));
    t.keys.push_back(field(grain_at, &ExplicitGrain::shape_name, ValueKind::String, "shape_name",
                           "Name of the [[shapes]] entry the grain takes (its vertices, scale and sphero_radius).")
                         .when("shape", {"named"}));
    t.keys.push_back(field(grain_at, &ExplicitGrain::position, ValueKind::Vector3, "position",
                           "Centre of the sphere or box; origin of a polyhedron's vertices or of a named shape's "
                           "(scaled) vertices.")
                         .unit("m"));
    t.keys.push_back(field(grain_at, &ExplicitGrain::orientation, ValueKind::Quaternion, "orientation",
                           "Orientation as a unit quaternion [w, x, y, z] (normalised when read).")
                         .unit("-")
                         .by_default(vec({1.0, 0.0, 0.0, 0.0})));
    t.keys.push_back(field(grain_at, &ExplicitGrain::velocity, ValueKind::Vector3, "velocity", "Initial velocity.")
                         .unit("m/s")
                         .by_default(vec({0.0, 0.0, 0.0})));
    t.keys.push_back(field(grain_at, &ExplicitGrain::angular_velocity, ValueKind::Vector3, "angular_velocity",
                           "Initial angular velocity, world frame.")
                         .unit("rad/s")
                         .by_default(vec({0.0, 0.0, 0.0})));
    t.keys.push_back(
        field(grain_at, &ExplicitGrain::material, ValueKind::String, "material", "Name of the grain's material."));
    tables.push_back(std::move(t));
  }
  {
    TableSpec t;
    t.name = "output";
    t.description = "What run.h5 records and how often.";
    t.resolve = resolve_output;
    t.keys.push_back(field(output_at, &OutputSettings::frame_interval, ValueKind::Real, "frame_interval",
                           "Simulated time between frames of grain state (the first frame is the initial state).")
                         .unit("s")
                         .by_default(make(0.01))
                         .positive());
    t.keys.push_back(field(output_at, &OutputSettings::series_interval, ValueKind::Real, "series_interval",
                           "Simulated time between samples of the energy and contact time series.")
                         .unit("s")
                         .derived("frame_interval / 10")
                         .positive());
    Value fields_default;
    fields_default.texts = known_frame_fields();
    t.keys.push_back(field(output_at, &OutputSettings::fields, ValueKind::StringList, "fields",
                           "Grain state written in every frame (position is required); \"contact_forces\" (off by "
                           "default) adds the touching grain pairs and the force on j from i, in /contacts of run.h5.")
                         .by_default(fields_default)
                         .choices(accepted_frame_fields())
                         .at_least(1));
    t.keys.push_back(field(output_at, &OutputSettings::checkpoint_interval, ValueKind::Real, "checkpoint_interval",
                           "Simulated time between checkpoints; 0: a checkpoint only at the end or on interruption.")
                         .unit("s")
                         .by_default(make(0.0))
                         .non_negative());
    t.keys.push_back(field(output_at, &OutputSettings::checkpoint_wall_interval, ValueKind::Real,
                           "checkpoint_wall_interval",
                           "Wall time between checkpoints, so that a run killed (SIGKILL, a lost node) loses at most "
                           "this much; 0: none by wall time.")
                         .unit("s")
                         .by_default(make(600.0))
                         .non_negative());
    t.keys.push_back(field(output_at, &OutputSettings::wall_loads, ValueKind::Boolean, "wall_loads",
                           "Whether the series holds the force and torque the grains put on each wall (48 bytes per "
                           "grain and wall on the device).")
                         .optional("true where a wall moves, else false"));
    t.keys.push_back(enum_field(output_at, &OutputSettings::surfaces,
                                {{"none", SurfaceFrames::None},
                                 {"first_and_last", SurfaceFrames::FirstAndLast},
                                 {"every_frame", SurfaceFrames::Every}},
                                "surfaces", "Frames for which run.xdmf carries the grains' polyhedral surfaces.")
                         .by_default(make(std::string("first_and_last"))));
    tables.push_back(std::move(t));
  }
  return tables;
}

// A key that does not apply to an element has no value there, so a reader
// of the values (the resolved scene's writer) need not follow a chain of
// conditions (generators: type, then cross_section or side_walls).
void hide_keys_that_do_not_apply(TableSpec& table) {
  for (std::size_t k = 0; k < table.keys.size(); ++k) {
    KeySpec& spec = table.keys[k];
    if (spec.condition_key.empty()) continue;
    const KeySpec* condition = nullptr;
    for (std::size_t j = 0; j < k; ++j)
      if (table.keys[j].key == spec.condition_key) condition = &table.keys[j];
    if (!condition)
      throw std::logic_error("scene schema: " + table.name + "." + spec.key + ": its condition key '" +
                             spec.condition_key + "' must come earlier in the table");
    spec.get = [value_of_key = spec.get, value_of_condition = condition->get, values = spec.condition_values](
                   const Scene& s, std::size_t i) -> std::optional<Value> {
      const auto current = value_of_condition(s, i);
      if (!current || std::find(values.begin(), values.end(), current->text) == values.end()) return std::nullopt;
      return value_of_key(s, i);
    };
  }
}

}  // namespace

const std::vector<TableSpec>& scene_tables() {
  static const std::vector<TableSpec> tables = [] {
    std::vector<TableSpec> built = build_tables();
    for (TableSpec& table : built) hide_keys_that_do_not_apply(table);
    return built;
  }();
  return tables;
}

const std::vector<KeySpec>& root_keys() {
  static const std::vector<KeySpec> keys = [] {
    std::vector<KeySpec> out;
    out.push_back(field(root_at, &Scene::gravity, ValueKind::Vector3, "gravity", "Gravitational acceleration.")
                      .unit("m/s^2")
                      .by_default(vec({0.0, 0.0, -9.81})));
    return out;
  }();
  return keys;
}

void check_scene(const Scene& scene, const std::map<std::string, Place>& places, Diagnostics& diagnostics) {
  auto place_of = [&](const std::string& path) {
    const auto it = places.find(path);
    return it == places.end() ? Place{scene.source, 0} : it->second;
  };
  std::vector<std::string> material_names;
  for (std::size_t i = 0; i < scene.materials.size(); ++i) {
    const std::string& name = scene.materials[i].name;
    if (std::find(material_names.begin(), material_names.end(), name) != material_names.end())
      diagnostics.error(place_of("materials[" + std::to_string(i) + "]"), "materials[" + std::to_string(i) + "].name",
                        "material \"" + name + "\" is defined twice; names must be unique");
    material_names.push_back(name);
  }
  if (scene.materials.empty())
    diagnostics.error(Place{scene.source, 0}, "materials",
                      "the scene has no material: add a [[materials]] table (name, density, normal_stiffness, "
                      "restitution or damping_ratio, friction)");
  if (scene.generators.empty() && scene.grains.empty())
    diagnostics.error(Place{scene.source, 0}, "",
                      "the scene has no grains: add a [[generators]] table or [[grains]] tables");

  auto check_reference = [&](const std::string& path, const std::string& name, const std::string& key = "material") {
    if (material_names.empty()) return;
    if (std::find(material_names.begin(), material_names.end(), name) == material_names.end())
      diagnostics.error(place_of(path), path + "." + key,
                        "no material called \"" + name + "\" (did you mean \"" + nearest(name, material_names) +
                            "\"?)");
  };
  std::set<std::string> wall_names;
  for (std::size_t i = 0; i < scene.walls.size(); ++i) {
    const std::string path = "walls[" + std::to_string(i) + "]";
    check_reference(path, scene.walls[i].material);
    if (!wall_names.insert(scene.walls[i].name).second)
      diagnostics.error(place_of(path), path + ".name", "wall \"" + scene.walls[i].name + "\" is defined twice");
  }
  std::vector<std::string> shape_names;
  for (std::size_t i = 0; i < scene.shapes.size(); ++i) {
    const std::string path = "shapes[" + std::to_string(i) + "]";
    if (std::find(shape_names.begin(), shape_names.end(), scene.shapes[i].name) != shape_names.end())
      diagnostics.error(place_of(path), path + ".name",
                        "shape \"" + scene.shapes[i].name + "\" is defined twice; names must be unique");
    shape_names.push_back(scene.shapes[i].name);
  }
  auto check_shape_reference = [&](const std::string& path, const std::string& name, const std::string& key) {
    if (std::find(shape_names.begin(), shape_names.end(), name) != shape_names.end()) return;
    const auto it = scene.key_places.find(path + "." + key);
    const Place place = it == scene.key_places.end() ? place_of(path) : Place{it->second, 0};
    if (shape_names.empty())
      diagnostics.error(place, path + "." + key,
                        "no shape called \"" + name + "\": the scene has no [[shapes]]; add one named \"" + name +
                            "\" (name, vertices or file, sphero_radius)");
    else
      diagnostics.error(place, path + "." + key,
                        "no shape called \"" + name + "\" (did you mean \"" + nearest(name, shape_names) +
                            "\"?): name a [[shapes]] entry");
  };
  std::set<std::string> generator_names;
  for (std::size_t i = 0; i < scene.generators.size(); ++i) {
    const std::string path = "generators[" + std::to_string(i) + "]";
    const Generator& g = scene.generators[i];
    check_reference(path, g.material);
    if (g.type == GeneratorType::SphereBed && g.side_walls) check_reference(path, g.wall_material, "wall_material");
    if (g.type == GeneratorType::Fill) check_shape_reference(path, g.shape, "shape");
    if (!generator_names.insert(g.name).second)
      diagnostics.error(place_of(path), path + ".name", "generator \"" + g.name + "\" is defined twice");
  }
  // Only vertices touch walls (docs/contact_model.md, Walls): exact for
  // planes and inside cylinders, not outside one.
  bool polyhedra = false;
  for (const Generator& g : scene.generators) polyhedra = polyhedra || g.type == GeneratorType::Column;
  for (const ExplicitGrain& g : scene.grains) polyhedra = polyhedra || g.shape != GrainShapeKind::Sphere;
  for (std::size_t i = 0; i < scene.walls.size() && polyhedra; ++i) {
    const Wall& w = scene.walls[i];
    const std::string path = "walls[" + std::to_string(i) + "]";
    if (w.type == WallType::Cylinder && !w.inside)
      diagnostics.error(place_of(path + ".inside"), path + ".inside",
                        "sphero-polyhedra cannot touch the outside of a cylinder (a face may rest on it between "
                        "its vertices, and only vertices touch walls): use spheres, or inside = true");
  }
  // A wall of a periodic domain must repeat with it: a plane perpendicular
  // to every periodic axis, a cylinder infinite along the one periodic axis
  // (core's validate_scene also checks the walls generators add, and rotations).
  for (std::size_t i = 0; i < scene.walls.size(); ++i) {
    const Wall& w = scene.walls[i];
    const std::string path = "walls[" + std::to_string(i) + "]";
    if (w.type == WallType::Mesh && !scene.domain.periodic.empty()) {
      diagnostics.error(place_of(path + ".type"), path + ".type",
                        "a mesh wall in a periodic domain is not supported (its triangles do not repeat with the "
                        "period): use plane or cylinder walls there, or drop domain.periodic");
      continue;
    }
    for (const std::string& axis : scene.domain.periodic) {
      if (axis.size() != 1 || axis[0] < 'x' || axis[0] > 'z') continue;  // refused by its own key
      const std::size_t a = static_cast<std::size_t>(axis[0] - 'x');
      const Vector3& d = w.type == WallType::Cylinder ? w.axis : w.normal;
      const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      if (!(len > 0)) continue;  // refused by its own key
      if (w.type == WallType::Plane && std::fabs(d[a]) > 1e-12 * len)
        diagnostics.error(place_of(path + ".normal"), path + ".normal",
                          "has a component along the periodic axis " + axis +
                              ": the plane does not repeat with the period; make the normal perpendicular to " +
                              axis + " or drop \"" + axis + "\" from domain.periodic");
      if (w.type == WallType::Cylinder && (std::fabs(d[a]) < (1 - 1e-12) * len || w.length != 0.0))
        diagnostics.error(place_of(path + ".axis"), path + ".axis",
                          "a cylinder across periodic boundaries must be infinite (length 0) with its axis along "
                          "the one periodic axis " + axis + ": align it or drop \"" + axis +
                              "\" from domain.periodic");
    }
  }
  for (std::size_t i = 0; i < scene.grains.size(); ++i) {
    const std::string path = "grains[" + std::to_string(i) + "]";
    const ExplicitGrain& g = scene.grains[i];
    check_reference(path, g.material);
    if (g.shape == GrainShapeKind::Named) {
      check_shape_reference(path, g.shape_name, "shape_name");
      if (std::find(shape_names.begin(), shape_names.end(), g.shape_name) == shape_names.end()) continue;
    }
    // A grain that starts inside a wall would be shot out by the first step.
    std::vector<Vector3> core;
    double r = g.sphero_radius;
    if (g.shape == GrainShapeKind::Sphere) {
      core.push_back({0.0, 0.0, 0.0});
      r = g.radius;
    } else if (g.shape == GrainShapeKind::Box) {
      const Vector3 h{0.5 * g.size[0] - r, 0.5 * g.size[1] - r, 0.5 * g.size[2] - r};
      for (int k = 0; k < 8; ++k) core.push_back({(k & 1 ? h[0] : -h[0]), (k & 2 ? h[1] : -h[1]), (k & 4 ? h[2] : -h[2])});
    } else if (g.shape == GrainShapeKind::Named) {
      const NamedShape& shape = scene.shape_named(g.shape_name);
      for (const Vector3& v : shape.vertices) core.push_back({shape.scale * v[0], shape.scale * v[1], shape.scale * v[2]});
      r = shape.sphero_radius;
    } else {
      core = g.vertices;
    }
    for (const Wall& w : scene.walls) {
      double lowest = std::numeric_limits<double>::infinity();
      for (const Vector3& local : core) {
        const Vector3 p = rotate(g.orientation, local);
        lowest = std::min(lowest, w.distance({g.position[0] + p[0], g.position[1] + p[1], g.position[2] + p[2]}) - r);
      }
      if (lowest < 0.0)
        diagnostics.error(place_of(path), path + ".position",
                          "the grain starts " + format_real(-lowest) + " m inside wall \"" + w.name +
                              "\": move it to the wall's side");
    }
  }
}

}  // namespace talus::io::schema
