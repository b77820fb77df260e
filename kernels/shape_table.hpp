#pragma once
// Flattened per-shape geometry of sphero-polyhedral cores on the device.
//
// Every Voronoi grain has its own shape, so the table holds many small shapes
// back to back in CSR form. Index conventions (all indices stored in the views
// are GLOBAL, i.e. already offset into the flat arrays; feature ids handed to
// the outside are LOCAL to their shape, see feature_pairs.hpp):
//   shape s owns vertices [vertex_begin(s), vertex_begin(s+1)),
//                edges    [edge_begin(s),   edge_begin(s+1)),
//                faces    [face_begin(s),   face_begin(s+1)).
//   face f has the loop face_loop[face_loop_begin(f) .. face_loop_begin(f+1)),
//   counter-clockwise seen from outside, so that side k runs from loop vertex k
//   to loop vertex k+1 (mod n) and the face interior is on its left.
//   face plane: dot(face_normal(f), x) = face_offset(f) in the body frame, with
//   face_normal the OUTWARD unit normal; face_depth(f) = how far the core
//   reaches behind the plane (max over core vertices of offset - n.x).
//   edge e joins edge_vertex(e,0) -> edge_vertex(e,1); its adjacent faces are
//   edge_face(e,0..1) (-1 where the core has no faces: point and segment cores)
//   and edge_face_slot(e,k) is the loop side of that face that is the edge.
//   vertex v has incident edges vertex_edges[vertex_edge_begin(v) ..) and
//   incident faces vertex_faces[vertex_face_begin(v) ..) with
//   vertex_face_slot = position of v in that face's loop.
// Bounding volumes for culling, body frame: core_radius(s) = max |v| over the
// core's vertices (origin = centre of mass), face_centre/face_radius = a sphere
// around each face. The dilated grain lies inside core_radius + sphero_radius.
//
// The host builder takes plain std::vector data (no Eigen, no core/ types) so
// the kernel layer stays independent of the host model. It validates the input
// (indices, convexity, planarity, outward loops, closed edge set) and throws
// std::invalid_argument saying what is wrong and how to fix it.
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <kernels/config.hpp>
#include <kernels/vec3.hpp>

namespace talus {

// One core, body frame. A point core (sphere) has 1 vertex, no edges, no faces;
// a segment core has 2 vertices and 1 edge; any other core is a closed convex
// polyhedron (or a flat convex polygon given as two opposite faces) with every
// edge on exactly two face loops.
struct ShapeCoreInput {
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 2>> edges;
  std::vector<std::vector<int>> faces;
  Real sphero_radius = 0;
};

struct ShapeTable {
  int shape_count = 0;
  DeviceView<int*> vertex_begin, edge_begin, face_begin;  // shape_count + 1
  DeviceView<Vec3*> vertices;                             // body frame
  DeviceView<int* [2]> edge_vertex;
  DeviceView<int* [2]> edge_face;
  DeviceView<int* [2]> edge_face_slot;
  DeviceView<int*> face_loop_begin;  // face count + 1
  DeviceView<int*> face_loop;
  DeviceView<Vec3*> face_normal;
  DeviceView<Real*> face_offset;
  DeviceView<Real*> face_depth;
  DeviceView<Vec3*> face_centre;
  DeviceView<Real*> face_radius;
  DeviceView<int*> vertex_edge_begin;  // vertex count + 1
  DeviceView<int*> vertex_edges;
  DeviceView<int*> vertex_face_begin;  // vertex count + 1
  DeviceView<int*> vertex_faces;
  DeviceView<int*> vertex_face_slot;
  DeviceView<Real*> sphero_radius;  // per shape
  DeviceView<Real*> core_radius;    // per shape

  KOKKOS_INLINE_FUNCTION Real bounding_radius(int s) const { return core_radius(s) + sphero_radius(s); }
};

namespace detail {

inline std::string shape_error_prefix(std::size_t s) {
  std::ostringstream os;
  os << "ShapeTable: shape " << s << ": ";
  return os.str();
}

// Copy a host std::vector into a fresh 1-D device view.
template <class T>
DeviceView<T*> to_device(const char* label, const std::vector<T>& host) {
  DeviceView<T*> view(Kokkos::ViewAllocateWithoutInitializing(label), host.size());
  auto mirror = Kokkos::create_mirror_view(view);
  for (std::size_t k = 0; k < host.size(); ++k) mirror(k) = host[k];
  Kokkos::deep_copy(view, mirror);
  return view;
}

inline DeviceView<int* [2]> pairs_to_device(const char* label, const std::vector<std::array<int, 2>>& host) {
  DeviceView<int* [2]> view(Kokkos::ViewAllocateWithoutInitializing(label), host.size());
  auto mirror = Kokkos::create_mirror_view(view);
  for (std::size_t k = 0; k < host.size(); ++k) {
    mirror(k, 0) = host[k][0];
    mirror(k, 1) = host[k][1];
  }
  Kokkos::deep_copy(view, mirror);
  return view;
}

}  // namespace detail

// Relative tolerance of the builder's planarity and convexity checks (times the
// core's size). Voronoi cells from voro++ are planar to ~1e-14 relative.
inline constexpr Real kShapeGeometryTolerance = 1e-9;

inline ShapeTable build_shape_table(const std::vector<ShapeCoreInput>& shapes) {
  using detail::shape_error_prefix;
  if (shapes.empty()) throw std::invalid_argument("ShapeTable: no shapes given; pass at least one core");

  std::vector<int> vertex_begin{0}, edge_begin{0}, face_begin{0}, face_loop_begin{0};
  std::vector<Vec3> vertices, face_normal, face_centre;
  std::vector<std::array<int, 2>> edge_vertex, edge_face, edge_face_slot;
  std::vector<int> face_loop;
  std::vector<Real> face_offset, face_depth, face_radius, sphero_radius, core_radius;
  std::vector<std::vector<int>> vertex_edges_nested, vertex_faces_nested, vertex_slots_nested;

  for (std::size_t s = 0; s < shapes.size(); ++s) {
    const ShapeCoreInput& in = shapes[s];
    const std::string where = shape_error_prefix(s);
    const int nv = static_cast<int>(in.vertices.size());
    const int ne = static_cast<int>(in.edges.size());
    const int nf = static_cast<int>(in.faces.size());
    const int v0 = static_cast<int>(vertices.size());
    const int e0 = static_cast<int>(edge_vertex.size());
    const int f0 = static_cast<int>(face_normal.size());

    if (!(std::isfinite(in.sphero_radius) && in.sphero_radius > 0))
      throw std::invalid_argument(where + "sphero_radius must be a positive finite length (the rounding of the core)");
    if (nv == 0) throw std::invalid_argument(where + "no vertices; a sphere is a core with one vertex at the origin");
    if (nf == 0 && !((nv == 1 && ne == 0) || (nv == 2 && ne == 1)))
      throw std::invalid_argument(where +
                                  "a core without faces must be a point (1 vertex) or a segment (2 vertices, 1 edge); "
                                  "give the face loops of a polyhedron");
    Real rmax = 0;
    for (const Vec3& v : in.vertices) {
      if (!(std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z)))
        throw std::invalid_argument(where + "vertex coordinates must be finite");
      rmax = std::max(rmax, std::sqrt(dot(v, v)));
    }
    const Real tol = kShapeGeometryTolerance * std::max(rmax, in.sphero_radius);

    // Edges: valid, distinct, non-degenerate.
    std::map<std::pair<int, int>, int> edge_of;
    for (int e = 0; e < ne; ++e) {
      const int a = in.edges[e][0], b = in.edges[e][1];
      if (a < 0 || a >= nv || b < 0 || b >= nv || a == b) {
        std::ostringstream os;
        os << where << "edge " << e << " (" << a << ", " << b << ") must join two different vertices in [0, " << nv
           << ")";
        throw std::invalid_argument(os.str());
      }
      if (norm(in.vertices[a] - in.vertices[b]) <= tol) {
        std::ostringstream os;
        os << where << "edge " << e << " has zero length; merge its vertices";
        throw std::invalid_argument(os.str());
      }
      const auto key = std::minmax(a, b);
      if (!edge_of.emplace(key, e).second) {
        std::ostringstream os;
        os << where << "edge " << e << " repeats an earlier edge; list each edge once";
        throw std::invalid_argument(os.str());
      }
      edge_vertex.push_back({v0 + a, v0 + b});
      edge_face.push_back({-1, -1});
      edge_face_slot.push_back({-1, -1});
    }

    std::vector<std::vector<int>> v_edges(nv), v_faces(nv), v_slots(nv);
    for (int e = 0; e < ne; ++e) {
      v_edges[in.edges[e][0]].push_back(e0 + e);
      v_edges[in.edges[e][1]].push_back(e0 + e);
    }

    // Faces: loops, planes (Newell normal), planarity, convexity, edge links.
    for (int f = 0; f < nf; ++f) {
      const std::vector<int>& loop = in.faces[f];
      const int n = static_cast<int>(loop.size());
      std::ostringstream fw;
      fw << where << "face " << f << ": ";
      if (n < 3) throw std::invalid_argument(fw.str() + "a face loop needs at least 3 vertices");
      Vec3 newell{0, 0, 0}, centre{0, 0, 0};
      for (int k = 0; k < n; ++k) {
        const int a = loop[k], b = loop[(k + 1) % n];
        if (a < 0 || a >= nv) throw std::invalid_argument(fw.str() + "loop vertex index out of range");
        if (b < 0 || b >= nv) throw std::invalid_argument(fw.str() + "loop vertex index out of range");
        const Vec3 p = in.vertices[a], q = in.vertices[b];
        newell += cross(p, q);
        centre += p;
      }
      centre = centre / Real(n);
      const Real area2 = norm(newell);
      if (!(area2 > tol * tol)) throw std::invalid_argument(fw.str() + "zero area; drop the face or fix its loop");
      const Vec3 normal = newell / area2;
      const Real offset = dot(normal, centre);
      Real depth = 0, radius = 0;
      for (int k = 0; k < n; ++k) {
        if (std::fabs(dot(normal, in.vertices[loop[k]]) - offset) > tol)
          throw std::invalid_argument(fw.str() + "loop vertices are not coplanar");
        radius = std::max(radius, norm(in.vertices[loop[k]] - centre));
      }
      for (int v = 0; v < nv; ++v) {
        const Real h = dot(normal, in.vertices[v]) - offset;
        if (h > tol)
          throw std::invalid_argument(fw.str() +
                                      "a core vertex lies outside the face plane: the core is not convex or the loop is "
                                      "clockwise seen from outside (loops must be counter-clockwise from outside)");
        depth = std::max(depth, -h);
      }
      for (int k = 0; k < n; ++k) {
        const int a = loop[k], b = loop[(k + 1) % n];
        const auto it = edge_of.find(std::minmax(a, b));
        if (it == edge_of.end()) {
          std::ostringstream os;
          os << fw.str() << "side (" << a << ", " << b << ") is not in the edge list; list every face side as an edge";
          throw std::invalid_argument(os.str());
        }
        std::array<int, 2>& ef = edge_face[e0 + it->second];
        std::array<int, 2>& es = edge_face_slot[e0 + it->second];
        const int which = ef[0] < 0 ? 0 : (ef[1] < 0 ? 1 : 2);
        if (which == 2) {
          std::ostringstream os;
          os << fw.str() << "edge " << it->second << " is on more than two faces";
          throw std::invalid_argument(os.str());
        }
        ef[which] = f0 + f;
        es[which] = k;
        v_faces[a].push_back(f0 + f);
        v_slots[a].push_back(k);
      }
      for (int k = 0; k < n; ++k) face_loop.push_back(v0 + loop[k]);
      face_loop_begin.push_back(static_cast<int>(face_loop.size()));
      face_normal.push_back(normal);
      face_offset.push_back(offset);
      face_depth.push_back(depth);
      face_centre.push_back(centre);
      face_radius.push_back(radius);
    }
    if (nf > 0) {
      for (int e = 0; e < ne; ++e)
        if (edge_face[e0 + e][1] < 0) {
          std::ostringstream os;
          os << where << "edge " << e << " is on fewer than two faces; the core surface must be closed";
          throw std::invalid_argument(os.str());
        }
    }

    for (int v = 0; v < nv; ++v) {
      vertices.push_back(in.vertices[v]);
      vertex_edges_nested.push_back(v_edges[v]);
      vertex_faces_nested.push_back(v_faces[v]);
      vertex_slots_nested.push_back(v_slots[v]);
    }
    vertex_begin.push_back(static_cast<int>(vertices.size()));
    edge_begin.push_back(static_cast<int>(edge_vertex.size()));
    face_begin.push_back(static_cast<int>(face_normal.size()));
    sphero_radius.push_back(in.sphero_radius);
    core_radius.push_back(rmax);
  }

  std::vector<int> vertex_edge_begin{0}, vertex_edges, vertex_face_begin{0}, vertex_faces, vertex_face_slot;
  for (std::size_t v = 0; v < vertices.size(); ++v) {
    for (int e : vertex_edges_nested[v]) vertex_edges.push_back(e);
    vertex_edge_begin.push_back(static_cast<int>(vertex_edges.size()));
    for (std::size_t k = 0; k < vertex_faces_nested[v].size(); ++k) {
      vertex_faces.push_back(vertex_faces_nested[v][k]);
      vertex_face_slot.push_back(vertex_slots_nested[v][k]);
    }
    vertex_face_begin.push_back(static_cast<int>(vertex_faces.size()));
  }

  using detail::to_device;
  ShapeTable t;
  t.shape_count = static_cast<int>(shapes.size());
  t.vertex_begin = to_device("shape.vertex_begin", vertex_begin);
  t.edge_begin = to_device("shape.edge_begin", edge_begin);
  t.face_begin = to_device("shape.face_begin", face_begin);
  t.vertices = to_device("shape.vertices", vertices);
  t.edge_vertex = detail::pairs_to_device("shape.edge_vertex", edge_vertex);
  t.edge_face = detail::pairs_to_device("shape.edge_face", edge_face);
  t.edge_face_slot = detail::pairs_to_device("shape.edge_face_slot", edge_face_slot);
  t.face_loop_begin = to_device("shape.face_loop_begin", face_loop_begin);
  t.face_loop = to_device("shape.face_loop", face_loop);
  t.face_normal = to_device("shape.face_normal", face_normal);
  t.face_offset = to_device("shape.face_offset", face_offset);
  t.face_depth = to_device("shape.face_depth", face_depth);
  t.face_centre = to_device("shape.face_centre", face_centre);
  t.face_radius = to_device("shape.face_radius", face_radius);
  t.vertex_edge_begin = to_device("shape.vertex_edge_begin", vertex_edge_begin);
  t.vertex_edges = to_device("shape.vertex_edges", vertex_edges);
  t.vertex_face_begin = to_device("shape.vertex_face_begin", vertex_face_begin);
  t.vertex_faces = to_device("shape.vertex_faces", vertex_faces);
  t.vertex_face_slot = to_device("shape.vertex_face_slot", vertex_face_slot);
  t.sphero_radius = to_device("shape.sphero_radius", sphero_radius);
  t.core_radius = to_device("shape.core_radius", core_radius);
  return t;
}

}  // namespace talus
