#pragma once
// Triangle-mesh walls (docs/mesh_walls.md): the triangles of every mesh wall
// of a scene on the device, their shared edges and vertices, a static cell
// grid of them, and the one rule that says which triangle feature a point's
// contact belongs to.
//
// A triangle is a flat core (its three vertices) dilated by its mesh's
// sphero-radius, touched from either side. Edges and vertices are global:
// two triangles that share an edge (or a vertex) name the same edge id, so a
// contact on it is one contact, whichever triangle found it. Invariants:
//  * vertex_tris and edge_tris list the incident triangles in ascending order;
//  * tri_edge(t, s) joins tri_vertex(t, s) and tri_vertex(t, (s + 1) % 3);
//  * a triangle is in every grid cell its box (widened by its sphero-radius)
//    touches; tri_cells holds that cell range, so a grain visits a triangle
//    once, in the first cell of its own range that the triangle is in.
#include <kernels/config.hpp>
#include <kernels/feature_distance.hpp>
#include <kernels/vec3.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace talus {

// One mesh wall as the step receives it: world-frame vertices, triangles by
// vertex index, the triangles' sphero-radius, the wall's index among the
// step's walls (its material row and its load row) and its reference point
// (the wall load's torque is about it).
struct MeshWallInput {
  int wall = 0;
  Real sphero_radius = 0;
  Vec3 point{0, 0, 0};
  std::vector<Vec3> vertices;
  std::vector<std::array<int, 3>> triangles;
};

enum class MeshFeature : int { Face = 0, Edge = 1, Vertex = 2 };

// Where a mesh stands at time t. Its triangles are kept as built (its pose
// at t = 0, reference point `point`); at t a point X of them stands at
// point + shift + rotate(turn, X - point): turned about its reference
// point, which has moved by `shift`. Its material moves at velocity +
// angular_velocity x (x - pivot). The still frame is the default.
struct MeshFrame {
  Vec3 point{0, 0, 0};
  Vec3 shift{0, 0, 0};
  Quat turn{1, 0, 0, 0};
  bool turns = false;  // the mesh's motion has an angular velocity
  Vec3 velocity{0, 0, 0};
  Vec3 angular_velocity{0, 0, 0};
  Vec3 pivot{0, 0, 0};

  // A world point in the mesh's frame (as built).
  KOKKOS_INLINE_FUNCTION Vec3 to_mesh(const Vec3& x) const {
    return turns ? point + rotate_inverse(turn, x - (point + shift)) : x - shift;
  }
  // A direction of the mesh's frame in the world.
  KOKKOS_INLINE_FUNCTION Vec3 to_world(const Vec3& d) const { return turns ? rotate(turn, d) : d; }
  KOKKOS_INLINE_FUNCTION Quat orientation_in_mesh(const Quat& q) const { return conjugate(turn) * q; }
  // The velocity of the mesh's material at world point x.
  KOKKOS_INLINE_FUNCTION Vec3 velocity_at(const Vec3& x) const {
    return turns ? velocity + cross(angular_velocity, x - pivot) : velocity;
  }
  // Where the reference point is now.
  KOKKOS_INLINE_FUNCTION Vec3 point_now() const { return point + shift; }
};

struct MeshWalls {
  int mesh_count = 0;
  int triangle_count = 0;
  DeviceView<int* [3]> tri_vertex;  // global vertex ids
  DeviceView<int* [3]> tri_edge;    // global edge ids
  DeviceView<Vec3*> tri_normal;     // unit, cross(v1 - v0, v2 - v0) / |.|
  DeviceView<int*> tri_mesh;
  DeviceView<Vec3*> vertex;         // world frame
  DeviceView<int*> vertex_tri_begin, vertex_tris;
  DeviceView<int*> edge_tri_begin, edge_tris;
  // A flat feature (an edge between two coplanar triangles, a vertex with
  // only such edges or on a straight stretch of the boundary) is covered by
  // the faces around it: no edge-edge or face-vertex contact is taken there.
  DeviceView<std::uint8_t*> edge_active, vertex_active;
  DeviceView<Real*> mesh_radius;  // per mesh
  DeviceView<int*> mesh_wall;     // per mesh: the wall's index
  DeviceView<Vec3*> mesh_point;   // per mesh: the wall's reference point
  // Per mesh, where it is now (MeshFrame; the step sets it for the meshes
  // that move). `moving`: some mesh has a prescribed motion.
  DeviceView<MeshFrame*> mesh_frame;
  DeviceView<std::uint8_t*> mesh_moves;
  bool moving = false;
  Real max_radius = 0;
  // The grid: cells of size `cell` from grid_lo, dims[3] of them.
  Vec3 grid_lo{0, 0, 0};
  Real cell = 1;
  int dims[3] = {0, 0, 0};
  DeviceView<int*> cell_begin, cell_tris;
  DeviceView<int* [6]> tri_cells;  // lo x, y, z, hi x, y, z

  KOKKOS_INLINE_FUNCTION Vec3 corner(const int t, const int s) const { return vertex(tri_vertex(t, s)); }
  KOKKOS_INLINE_FUNCTION int edge_owner(const int e) const { return edge_tris(edge_tri_begin(e)); }
  KOKKOS_INLINE_FUNCTION int vertex_owner(const int v) const { return vertex_tris(vertex_tri_begin(v)); }
  KOKKOS_INLINE_FUNCTION int mesh_of_edge(const int e) const { return tri_mesh(edge_owner(e)); }
  KOKKOS_INLINE_FUNCTION int mesh_of_vertex(const int v) const { return tri_mesh(vertex_owner(v)); }
};

// Slot (0..2) of global edge e in triangle t, or of global vertex v.
KOKKOS_INLINE_FUNCTION int edge_slot(const MeshWalls& m, const int t, const int e) {
  return m.tri_edge(t, 0) == e ? 0 : (m.tri_edge(t, 1) == e ? 1 : 2);
}
KOKKOS_INLINE_FUNCTION int vertex_slot(const MeshWalls& m, const int t, const int v) {
  return m.tri_vertex(t, 0) == v ? 0 : (m.tri_vertex(t, 1) == v ? 1 : 2);
}

// Side of p at edge slot s of triangle t: polygon_side (feature_distance.hpp)
// with the triangle's loop, +1 towards the triangle's inside.
KOKKOS_INLINE_FUNCTION int triangle_side(const MeshWalls& m, const int t, const int s, const Vec3& p) {
  return polygon_side(m.corner(t, s), m.corner(t, s + 1 < 3 ? s + 1 : 0), m.tri_normal(t), p);
}

KOKKOS_INLINE_FUNCTION bool in_closed_face(const MeshWalls& m, const int t, const Vec3& p) {
  return triangle_side(m, t, 0, p) >= 0 && triangle_side(m, t, 1, p) >= 0 && triangle_side(m, t, 2, p) >= 0;
}

// In the plane of triangle t, the perpendicular to edge slot s pointing away
// from the triangle (length |edge|).
KOKKOS_INLINE_FUNCTION Vec3 edge_outward(const MeshWalls& m, const int t, const int s) {
  const Vec3 a = m.corner(t, s), b = m.corner(t, s + 1 < 3 ? s + 1 : 0);
  return cross(b - a, m.tri_normal(t));  // the loop is counter-clockwise about the normal
}

// The closest feature of triangle t to a point, and that feature's closest point.
struct MeshPointFeature {
  MeshFeature kind;
  int slot;  // edge or vertex slot in the triangle (Face: -1)
  Vec3 closest;
};

KOKKOS_INLINE_FUNCTION MeshPointFeature closest_triangle_feature(const MeshWalls& m, const int t, const Vec3& p) {
  const Vec3 n = m.tri_normal(t);
  if (in_closed_face(m, t, p)) return {MeshFeature::Face, -1, p - dot(p - m.corner(t, 0), n) * n};
  // Outside: the nearest point of the boundary, first strictly smaller
  // distance in slot order (as point_polygon_distance).
  Real best = -1;
  MeshPointFeature out{MeshFeature::Edge, 0, p};
  for (int s = 0; s < 3; ++s) {
    const Vec3 a = m.corner(t, s), b = m.corner(t, s + 1 < 3 ? s + 1 : 0);
    const Vec3 w = b - a;
    const Real E = dot(w, w);
    const Real u = E > Real(0) ? clamp01(dot(p - a, w) / E) : Real(0);
    const Vec3 c = a + u * w;
    const Real d2 = norm2(p - c);
    if (best < Real(0) || d2 < best) {
      best = d2;
      const Real tie = kTieTolerance * E;
      if (dot(p - a, w) <= tie)
        out = {MeshFeature::Vertex, s, a};
      else if (dot(p - b, a - b) <= tie)
        out = {MeshFeature::Vertex, s + 1 < 3 ? s + 1 : 0, b};
      else
        out = {MeshFeature::Edge, s, c};
    }
  }
  return out;
}

// The contact of a point (a sphere's centre, a grain's core vertex) with
// triangle t, under the exclusive rule: each point near the mesh has one
// contact per locally nearest feature of the mesh, taken by one triangle.
//  * Face: the point projects into the closed triangle. On a boundary it
//    shares with triangles whose closed faces also hold its projection (a
//    flat mesh's diagonal), the lowest such triangle takes it.
//  * Edge: the point lies strictly outside every triangle of the edge,
//    across it, and projects strictly inside the edge (the edge's own
//    region; empty where the triangles are coplanar: the faces cover it).
//    The lowest incident triangle whose nearest feature is the edge takes it.
//  * Vertex: the point is strictly in the vertex's region of every incident
//    triangle; the lowest incident triangle takes it.
// `id` is the feature's global id (triangle, edge or vertex).
struct MeshPointContact {
  bool owned;
  MeshFeature kind;
  int id;
  Vec3 closest;
};

KOKKOS_INLINE_FUNCTION MeshPointContact mesh_point_contact(const MeshWalls& m, const int t, const Vec3& p) {
  const MeshPointFeature f = closest_triangle_feature(m, t, p);
  MeshPointContact c{false, f.kind, t, f.closest};
  if (f.kind == MeshFeature::Face) {
    c.owned = true;
    int ties = 0, tied_slot = -1, corner = -1;
    for (int s = 0; s < 3; ++s)
      if (triangle_side(m, t, s, p) == 0) {
        if (tied_slot >= 0) corner = (s == tied_slot + 1) ? s : tied_slot;  // the vertex between two tied sides
        tied_slot = s;
        ++ties;
      }
    if (ties == 1) {
      const int e = m.tri_edge(t, tied_slot);
      for (int k = m.edge_tri_begin(e); k < m.edge_tri_begin(e + 1) && m.edge_tris(k) < t; ++k)
        if (in_closed_face(m, m.edge_tris(k), p)) c.owned = false;
    } else if (ties >= 2) {
      if (ties == 3) corner = 0;  // a degenerate triangle: any corner
      const int v = m.tri_vertex(t, corner);
      for (int k = m.vertex_tri_begin(v); k < m.vertex_tri_begin(v + 1) && m.vertex_tris(k) < t; ++k)
        if (in_closed_face(m, m.vertex_tris(k), p)) c.owned = false;
    }
    return c;
  }
  if (f.kind == MeshFeature::Edge) {
    const int e = m.tri_edge(t, f.slot);
    c.id = e;
    c.owned = true;
    for (int k = m.edge_tri_begin(e); k < m.edge_tri_begin(e + 1); ++k) {
      const int u = m.edge_tris(k);
      if (triangle_side(m, u, edge_slot(m, u, e), p) != -1) {
        c.owned = false;
        return c;
      }
      if (u < t) {
        const MeshPointFeature g = closest_triangle_feature(m, u, p);
        if (g.kind == MeshFeature::Edge && m.tri_edge(u, g.slot) == e) c.owned = false;
      }
    }
    return c;
  }
  const int v = m.tri_vertex(t, f.slot);
  c.id = v;
  c.owned = m.vertex_owner(v) == t;
  const Vec3 q = m.vertex(v);
  for (int k = m.vertex_tri_begin(v); k < m.vertex_tri_begin(v + 1) && c.owned; ++k) {
    const int u = m.vertex_tris(k), s = vertex_slot(m, u, v);
    const Vec3 a = m.corner(u, s + 1 < 3 ? s + 1 : 0), b = m.corner(u, s > 0 ? s - 1 : 2);
    if (!(dot(p - q, a - q) < -kTieTolerance * norm2(a - q)) || !(dot(p - q, b - q) < -kTieTolerance * norm2(b - q)))
      c.owned = false;
  }
  return c;
}

// Whether direction d (from the mesh towards a grain) is in the closed
// region of edge e: outside or on every incident triangle's face, across
// the edge (an edge-edge contact's normal).
KOKKOS_INLINE_FUNCTION bool in_edge_region(const MeshWalls& m, const int e, const Vec3& d) {
  for (int k = m.edge_tri_begin(e); k < m.edge_tri_begin(e + 1); ++k) {
    const int u = m.edge_tris(k);
    const Vec3 out = edge_outward(m, u, edge_slot(m, u, e));
    if (dot(d, out) < -kTieTolerance * norm(out) * norm(d)) return false;
  }
  return true;
}

// Whether direction d is in the closed region of vertex v: for every
// incident triangle, d does not point along either of its edges from v.
KOKKOS_INLINE_FUNCTION bool in_vertex_region(const MeshWalls& m, const int v, const Vec3& d) {
  const Vec3 q = m.vertex(v);
  for (int k = m.vertex_tri_begin(v); k < m.vertex_tri_begin(v + 1); ++k) {
    const int u = m.vertex_tris(k), s = vertex_slot(m, u, v);
    const Vec3 a = m.corner(u, s + 1 < 3 ? s + 1 : 0) - q, b = m.corner(u, s > 0 ? s - 1 : 2) - q;
    if (dot(d, a) > kTieTolerance * norm(a) * norm(d) || dot(d, b) > kTieTolerance * norm(b) * norm(d)) return false;
  }
  return true;
}

// The frames the mesh walls are touched in: f(frame, MeshFrame) for the
// still meshes (frame -1, the still frame), then for each moving mesh
// (frame = its index). A grain meets a moving mesh in the mesh's own frame,
// where its triangles and grid are those built: the grain placed there by
// MeshFrame::to_mesh; its contacts are turned back into the world, with the
// grain's velocity taken relative to the mesh's material.
template <class F>
KOKKOS_INLINE_FUNCTION void for_each_mesh_frame(const MeshWalls& m, const F& f) {
  f(-1, MeshFrame{});
  if (!m.moving) return;
  for (int k = 0; k < m.mesh_count; ++k)
    if (m.mesh_moves(k)) f(k, m.mesh_frame(k));
}

// The frame of mesh k (the still frame for a mesh that does not move).
KOKKOS_INLINE_FUNCTION MeshFrame frame_of_mesh(const MeshWalls& m, const int k) {
  return m.moving && m.mesh_moves(k) ? m.mesh_frame(k) : MeshFrame{};
}

// Whether triangle t is touched in frame `frame` (for_each_mesh_frame).
KOKKOS_INLINE_FUNCTION bool in_mesh_frame(const MeshWalls& m, const int t, const int frame) {
  if (frame >= 0) return m.tri_mesh(t) == frame;
  return !m.moving || !m.mesh_moves(m.tri_mesh(t));
}

// Calls f(t) once for every triangle whose cell range meets the cells of the
// box [lo, hi], in cell order, then triangle order within a cell.
template <class F>
KOKKOS_INLINE_FUNCTION void for_each_near_triangle(const MeshWalls& m, const Vec3& lo, const Vec3& hi, const F& f) {
  if (m.triangle_count == 0) return;
  int c0[3], c1[3];
  const Real l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z}, g[3] = {m.grid_lo.x, m.grid_lo.y, m.grid_lo.z};
  for (int a = 0; a < 3; ++a) {
    const Real x0 = (l[a] - g[a]) / m.cell, x1 = (h[a] - g[a]) / m.cell;
    if (!(x1 >= 0) || !(x0 < m.dims[a])) return;  // the box misses the grid (or is not finite)
    c0[a] = x0 < 0 ? 0 : static_cast<int>(x0);
    c1[a] = x1 >= m.dims[a] ? m.dims[a] - 1 : static_cast<int>(x1);
  }
  for (int z = c0[2]; z <= c1[2]; ++z)
    for (int y = c0[1]; y <= c1[1]; ++y)
      for (int x = c0[0]; x <= c1[0]; ++x) {
        const int cell = x + m.dims[0] * (y + m.dims[1] * z);
        for (int k = m.cell_begin(cell); k < m.cell_begin(cell + 1); ++k) {
          const int t = m.cell_tris(k);
          const int first[3] = {m.tri_cells(t, 0) > c0[0] ? m.tri_cells(t, 0) : c0[0],
                                m.tri_cells(t, 1) > c0[1] ? m.tri_cells(t, 1) : c0[1],
                                m.tri_cells(t, 2) > c0[2] ? m.tri_cells(t, 2) : c0[2]};
          if (first[0] == x && first[1] == y && first[2] == z) f(t);
        }
      }
}

namespace detail {

template <class T>
DeviceView<T*> upload_vector(const char* label, const std::vector<T>& host) {
  DeviceView<T*> out(std::string(label), host.size());
  auto mirror = Kokkos::create_mirror_view(out);
  for (std::size_t k = 0; k < host.size(); ++k) mirror(k) = host[k];
  Kokkos::deep_copy(out, mirror);
  return out;
}

template <int N>
DeviceView<int* [N]> upload_rows(const char* label, const std::vector<std::array<int, N>>& host) {
  DeviceView<int* [N]> out(std::string(label), host.size());
  auto mirror = Kokkos::create_mirror_view(out);
  for (std::size_t k = 0; k < host.size(); ++k)
    for (int c = 0; c < N; ++c) mirror(k, c) = host[k][c];
  Kokkos::deep_copy(out, mirror);
  return out;
}

inline void csr(const std::vector<std::vector<int>>& lists, std::vector<int>& begin, std::vector<int>& items) {
  begin.assign(1, 0);
  items.clear();
  for (const auto& l : lists) {
    items.insert(items.end(), l.begin(), l.end());
    begin.push_back(static_cast<int>(items.size()));
  }
}

inline Vec3 unit(const Vec3& v) {
  const Real n = norm(v);
  return n > 0 ? v / n : Vec3{0, 0, 0};
}

}  // namespace detail

// Two unit normals of one plane (either orientation), to rounding.
inline bool coplanar_normals(const Vec3& a, const Vec3& b) { return norm(cross(a, b)) <= Real(1e-9); }

// The meshes on the device, with the grid. `reach` is the largest distance
// from a grain's centre at which it can touch a triangle's core beyond the
// triangle's sphero-radius (the largest bounding radius). Throws
// std::invalid_argument for a degenerate triangle or an index out of range.
// On a mesh finer than the grains, a grain visits about (2 reach + cell)^2
// / (2 reach)^2 times its near triangles: 2 with a cell of the reach.
inline MeshWalls build_mesh_walls(const std::vector<MeshWallInput>& meshes, const Real reach) {
  MeshWalls out;
  out.mesh_count = static_cast<int>(meshes.size());
  std::vector<Vec3> vertex;
  std::vector<std::array<int, 3>> tri_vertex, tri_edge;
  std::vector<Vec3> tri_normal;
  std::vector<int> tri_mesh, mesh_wall;
  std::vector<Real> mesh_radius;
  std::vector<Vec3> mesh_point;
  std::vector<std::array<int, 2>> edge_vertex;
  std::map<std::pair<int, int>, int> edge_of;
  for (std::size_t mi = 0; mi < meshes.size(); ++mi) {
    const MeshWallInput& mesh = meshes[mi];
    const std::string where = "mesh wall " + std::to_string(mesh.wall);
    if (!(mesh.sphero_radius > 0)) throw std::invalid_argument(where + ": the sphero-radius must be > 0");
    const int base = static_cast<int>(vertex.size());
    vertex.insert(vertex.end(), mesh.vertices.begin(), mesh.vertices.end());
    for (std::size_t k = 0; k < mesh.triangles.size(); ++k) {
      std::array<int, 3> tv = mesh.triangles[k];
      for (int& v : tv) {
        if (v < 0 || v >= static_cast<int>(mesh.vertices.size()))
          throw std::invalid_argument(where + ": triangle " + std::to_string(k) + " names vertex " +
                                      std::to_string(v) + " of " + std::to_string(mesh.vertices.size()));
        v += base;
      }
      const Vec3 n = cross(vertex[tv[1]] - vertex[tv[0]], vertex[tv[2]] - vertex[tv[0]]);
      const Real longest = std::max({norm2(vertex[tv[1]] - vertex[tv[0]]), norm2(vertex[tv[2]] - vertex[tv[1]]),
                                     norm2(vertex[tv[0]] - vertex[tv[2]])});
      if (!(norm(n) > Real(1e-12) * longest))
        throw std::invalid_argument(where + ": triangle " + std::to_string(k) +
                                    " is degenerate (no area): remove it from the mesh");
      std::array<int, 3> te{};
      for (int s = 0; s < 3; ++s) {
        const int a = tv[s], b = tv[(s + 1) % 3];
        const auto key = std::make_pair(std::min(a, b), std::max(a, b));
        auto it = edge_of.find(key);
        if (it == edge_of.end()) {
          it = edge_of.emplace(key, static_cast<int>(edge_vertex.size())).first;
          edge_vertex.push_back({key.first, key.second});
        }
        te[s] = it->second;
      }
      tri_vertex.push_back(tv);
      tri_edge.push_back(te);
      tri_normal.push_back(detail::unit(n));
      tri_mesh.push_back(static_cast<int>(mi));
    }
    mesh_wall.push_back(mesh.wall);
    mesh_radius.push_back(mesh.sphero_radius);
    mesh_point.push_back(mesh.point);
    out.max_radius = std::max(out.max_radius, mesh.sphero_radius);
  }
  const int nt = static_cast<int>(tri_vertex.size()), nv = static_cast<int>(vertex.size()),
            ne = static_cast<int>(edge_vertex.size());
  out.triangle_count = nt;
  std::vector<std::vector<int>> vertex_tris(nv), edge_tris(ne);
  for (int t = 0; t < nt; ++t)
    for (int s = 0; s < 3; ++s) {
      vertex_tris[tri_vertex[t][s]].push_back(t);
      edge_tris[tri_edge[t][s]].push_back(t);
    }
  // Active features (MeshWalls): an edge unless it joins exactly two
  // coplanar triangles; a vertex if one of its edges is active, unless its
  // only active edges are two collinear boundary edges.
  std::vector<std::uint8_t> edge_active(ne), vertex_active(nv);
  for (int e = 0; e < ne; ++e)
    edge_active[e] = !(edge_tris[e].size() == 2 &&
                       coplanar_normals(tri_normal[edge_tris[e][0]], tri_normal[edge_tris[e][1]]));
  std::vector<std::vector<int>> vertex_edges(nv);
  for (int e = 0; e < ne; ++e)
    for (int c = 0; c < 2; ++c) vertex_edges[edge_vertex[e][c]].push_back(e);
  for (int v = 0; v < nv; ++v) {
    std::vector<int> active;
    bool other = false;
    for (int e : vertex_edges[v])
      if (edge_active[e]) {
        active.push_back(e);
        other = other || edge_tris[e].size() != 1;
      }
    bool flat = !active.empty() && !other && active.size() == 2;
    if (flat) {
      const int a = edge_vertex[active[0]][0] == v ? edge_vertex[active[0]][1] : edge_vertex[active[0]][0];
      const int b = edge_vertex[active[1]][0] == v ? edge_vertex[active[1]][1] : edge_vertex[active[1]][0];
      const Vec3 u = detail::unit(vertex[a] - vertex[v]), w = detail::unit(vertex[b] - vertex[v]);
      flat = norm(cross(u, w)) <= Real(1e-9) && dot(u, w) < 0;
    }
    vertex_active[v] = !active.empty() && !flat;
  }
  // The grid: cells of at least reach + half the largest sphero-radius (a
  // grain's box spans at most 3 per axis) and at least the mean triangle
  // size (a triangle spans few), at most about 8 per triangle.
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  std::vector<std::array<Vec3, 2>> box(nt);
  double mean_size = 0;
  for (int t = 0; t < nt; ++t) {
    const Real r = mesh_radius[tri_mesh[t]];
    Vec3 bl = vertex[tri_vertex[t][0]], bh = bl;
    for (int s = 1; s < 3; ++s) {
      const Vec3 p = vertex[tri_vertex[t][s]];
      bl = {std::min(bl.x, p.x), std::min(bl.y, p.y), std::min(bl.z, p.z)};
      bh = {std::max(bh.x, p.x), std::max(bh.y, p.y), std::max(bh.z, p.z)};
    }
    mean_size += std::max({bh.x - bl.x, bh.y - bl.y, bh.z - bl.z}) / std::max(nt, 1);
    bl = bl - Vec3{r, r, r};
    bh = bh + Vec3{r, r, r};
    box[t] = {bl, bh};
    lo = {std::min(lo.x, bl.x), std::min(lo.y, bl.y), std::min(lo.z, bl.z)};
    hi = {std::max(hi.x, bh.x), std::max(hi.y, bh.y), std::max(hi.z, bh.z)};
  }
  Real cell = std::max<Real>(reach + Real(0.5) * out.max_radius, mean_size);
  if (nt > 0) {
    const Vec3 span = hi - lo;
    cell = std::max<Real>(cell, 1e-9 * std::max({span.x, span.y, span.z}));
    const auto count = [&](Real h) {
      return (std::floor(span.x / h) + 1) * (std::floor(span.y / h) + 1) * (std::floor(span.z / h) + 1);
    };
    while (count(cell) > 8.0 * nt + 64) cell *= Real(1.25);
  }
  out.grid_lo = lo;
  out.cell = cell;
  const Vec3 span = nt > 0 ? hi - lo : Vec3{0, 0, 0};
  out.dims[0] = static_cast<int>(std::floor(span.x / cell)) + 1;
  out.dims[1] = static_cast<int>(std::floor(span.y / cell)) + 1;
  out.dims[2] = static_cast<int>(std::floor(span.z / cell)) + 1;
  const int cells = out.dims[0] * out.dims[1] * out.dims[2];
  std::vector<std::vector<int>> cell_tris(static_cast<std::size_t>(cells));
  std::vector<std::array<int, 6>> tri_cells(nt);
  for (int t = 0; t < nt; ++t) {
    const Real l[3] = {box[t][0].x - lo.x, box[t][0].y - lo.y, box[t][0].z - lo.z};
    const Real h[3] = {box[t][1].x - lo.x, box[t][1].y - lo.y, box[t][1].z - lo.z};
    for (int a = 0; a < 3; ++a) {
      tri_cells[t][a] = std::clamp(static_cast<int>(std::floor(l[a] / cell)), 0, out.dims[a] - 1);
      tri_cells[t][a + 3] = std::clamp(static_cast<int>(std::floor(h[a] / cell)), 0, out.dims[a] - 1);
    }
    for (int z = tri_cells[t][2]; z <= tri_cells[t][5]; ++z)
      for (int y = tri_cells[t][1]; y <= tri_cells[t][4]; ++y)
        for (int x = tri_cells[t][0]; x <= tri_cells[t][3]; ++x)
          cell_tris[static_cast<std::size_t>(x + out.dims[0] * (y + out.dims[1] * z))].push_back(t);
  }
  std::vector<int> begin, items;
  out.vertex = detail::upload_vector("mesh_vertex", vertex);
  out.tri_vertex = detail::upload_rows<3>("mesh_tri_vertex", tri_vertex);
  out.tri_edge = detail::upload_rows<3>("mesh_tri_edge", tri_edge);
  out.tri_normal = detail::upload_vector("mesh_tri_normal", tri_normal);
  out.tri_mesh = detail::upload_vector("mesh_tri_mesh", tri_mesh);
  detail::csr(vertex_tris, begin, items);
  out.vertex_tri_begin = detail::upload_vector("mesh_vertex_tri_begin", begin);
  out.vertex_tris = detail::upload_vector("mesh_vertex_tris", items);
  detail::csr(edge_tris, begin, items);
  out.edge_tri_begin = detail::upload_vector("mesh_edge_tri_begin", begin);
  out.edge_tris = detail::upload_vector("mesh_edge_tris", items);
  out.edge_active = detail::upload_vector("mesh_edge_active", edge_active);
  out.vertex_active = detail::upload_vector("mesh_vertex_active", vertex_active);
  out.mesh_radius = detail::upload_vector("mesh_radius", mesh_radius);
  out.mesh_wall = detail::upload_vector("mesh_wall", mesh_wall);
  out.mesh_point = detail::upload_vector("mesh_point", mesh_point);
  out.mesh_frame = DeviceView<MeshFrame*>("mesh_frame", meshes.size());
  out.mesh_moves = DeviceView<std::uint8_t*>("mesh_moves", meshes.size());
  detail::csr(cell_tris, begin, items);
  out.cell_begin = detail::upload_vector("mesh_cell_begin", begin);
  out.cell_tris = detail::upload_vector("mesh_cell_tris", items);
  DeviceView<int* [6]> cells_view("mesh_tri_cells", static_cast<std::size_t>(nt));
  auto mirror = Kokkos::create_mirror_view(cells_view);
  for (int t = 0; t < nt; ++t)
    for (int c = 0; c < 6; ++c) mirror(t, c) = tri_cells[t][c];
  Kokkos::deep_copy(cells_view, mirror);
  out.tri_cells = cells_view;
  return out;
}

}  // namespace talus
