#pragma once
// Feature pairs of one pair of sphero-polyhedral grains, device functions:
// the listing walk (for_each_feature_pair: every feature pair whose closed
// features are within r_i + r_j + margin, after bounding-sphere culls, in a
// fixed order) and the evaluation of one listed pair under the exclusive
// rules (evaluate_feature_pair). The rules, normals, ties and limits are
// docs/narrow_phase.md.
//
// Invariants the code keeps: each contact region belongs to exactly one
// feature pair, because every boundary between two regions is decided by the
// same predicate call on both of its sides, with values within kTieTolerance
// snapped to the boundary; the listing order (kinds in FeatureKind order,
// then feature on i, then on j) is the same on every backend, so ids ascend
// within a grain pair and a count and a fill pass agree.

#include <cstdint>

#include <kernels/config.hpp>
#include <kernels/feature_distance.hpp>
#include <kernels/periodic_box.hpp>
#include <kernels/shape_table.hpp>
#include <kernels/vec3.hpp>

namespace talus {

enum class FeatureKind : int {
  VertexFace = 0,
  FaceVertex = 1,
  EdgeEdge = 2,
  VertexEdge = 3,
  EdgeVertex = 4,
  VertexVertex = 5,
};

// Stable id of a feature pair within its grain pair: kind and the two features'
// indices LOCAL to their shapes (the same after every rebuild).
using FeaturePairId = std::uint64_t;

KOKKOS_INLINE_FUNCTION FeaturePairId make_feature_pair_id(FeatureKind kind, int feature_i, int feature_j) {
  return (static_cast<std::uint64_t>(kind) << 56) | (static_cast<std::uint64_t>(feature_i) << 28) |
         static_cast<std::uint64_t>(feature_j);
}
KOKKOS_INLINE_FUNCTION FeatureKind feature_pair_kind(FeaturePairId id) { return static_cast<FeatureKind>(id >> 56); }
KOKKOS_INLINE_FUNCTION int feature_pair_i(FeaturePairId id) { return static_cast<int>((id >> 28) & 0xFFFFFFFu); }
KOKKOS_INLINE_FUNCTION int feature_pair_j(FeaturePairId id) { return static_cast<int>(id & 0xFFFFFFFu); }

// A grain's pose: centre of mass, body-to-world rotation, shape index, and
// optionally this step's world-frame copies of its core vertices and face
// normals (polyhedral/world_frame.hpp's WorldFrameCache: vertex v of the shape is
// world_vertices[v + vertex_shift], face f's normal world_normals[f +
// face_shift]). Without them (null) every access rotates the body-frame value;
// the cache holds bitwise the same expression, computed once per step.
// `image`: the periodic image shift of this pose (kernels/periodic_box.hpp),
// already in `position` and added to every cached vertex read (zero: none).
struct GrainPose {
  Vec3 position;
  Quat orientation;
  int shape;
  const Vec3* world_vertices = nullptr;
  int vertex_shift = 0;
  const Vec3* world_normals = nullptr;
  int face_shift = 0;
  Vec3 image{0, 0, 0};
};

// Feature pair geometry: the contact (valid = the exclusive rule holds) and the
// distance between the closed features used for listing.
struct FeaturePairGeometry {
  FeatureDistance contact;
  Real separation;
};

namespace narrow {

KOKKOS_INLINE_FUNCTION Vec3 world_vertex(const ShapeTable& t, const GrainPose& g, int v) {
  if (g.world_vertices) return shifted(g.world_vertices[v + g.vertex_shift], g.image);
  return g.position + rotate(g.orientation, t.vertices(v));
}
KOKKOS_INLINE_FUNCTION Vec3 world_face_normal(const ShapeTable& t, const GrainPose& g, int f) {
  if (g.world_normals) return g.world_normals[f + g.face_shift];
  return rotate(g.orientation, t.face_normal(f));
}
KOKKOS_INLINE_FUNCTION Vec3 world_face_centre(const ShapeTable& t, const GrainPose& g, int f) {
  return g.position + rotate(g.orientation, t.face_centre(f));
}
KOKKOS_INLINE_FUNCTION int other_vertex(const ShapeTable& t, int e, int v) {
  return t.edge_vertex(e, 0) == v ? t.edge_vertex(e, 1) : t.edge_vertex(e, 0);
}

// Loop vertex k of face f in world frame (the accessor point_polygon_distance
// and face_side share, so both compute bitwise the same side values).
struct WorldLoopVertex {
  const ShapeTable& t;
  const GrainPose& g;
  int begin;
  KOKKOS_INLINE_FUNCTION Vec3 operator()(int k) const { return world_vertex(t, g, t.face_loop(begin + k)); }
};

KOKKOS_INLINE_FUNCTION int face_side(const ShapeTable& t, const GrainPose& g, int f, int slot, const Vec3& p) {
  const int begin = t.face_loop_begin(f), n = t.face_loop_begin(f + 1) - begin;
  const WorldLoopVertex loop{t, g, begin};
  return polygon_side(loop(slot), loop(slot + 1 < n ? slot + 1 : 0), world_face_normal(t, g, f), p);
}

// dot(p - a, b - a) <= 0 (within the tie tolerance): p projects at or before
// a along a -> b (p is in a's half of the space cut at a across the edge).
KOKKOS_INLINE_FUNCTION bool projects_past(const Vec3& p, const Vec3& a, const Vec3& b) {
  return dot(p - a, b - a) <= kTieTolerance * dot(b - a, b - a);
}

// Does moving from v towards v_other bring the point closer to the line
// b0 -> b1 (beyond the tie tolerance)? Only called for edges that are not
// parallel (crossing_owns tests that first).
KOKKOS_INLINE_FUNCTION bool approaches(const Vec3& v, const Vec3& v_other, const Vec3& b0, const Vec3& b1) {
  const Vec3 u = v_other - v, w = b1 - b0;
  const Real E = dot(w, w);
  const Vec3 q = b0 + (dot(v - b0, w) / E) * w;
  return dot(u, q - v) > kTieTolerance * compat::sqrt(dot(u, u) * E);
}

// The crossing rule of two edges a0 -> a1 and b0 -> b1: not parallel, and the
// closest points of their lines strictly inside both (approaches() true at
// all four endpoints). The E–E pair owns the contact exactly where this
// holds; a vertex of either edge defers to its edge only where it holds. The
// same four calls in either argument order (a conjunction, and
// edges_parallel is symmetric), so E–E, V–E and E–V decide bitwise alike.
KOKKOS_INLINE_FUNCTION bool crossing_owns(const Vec3& a0, const Vec3& a1, const Vec3& b0, const Vec3& b1) {
  if (edges_parallel(a1 - a0, b1 - b0)) return false;
  return approaches(a0, a1, b0, b1) && approaches(a1, a0, b0, b1) && approaches(b0, b1, a0, a1) &&
         approaches(b1, b0, a0, a1);
}

// Orientation reference for n at p_i (on grain a) and p_j (on grain b).
KOKKOS_INLINE_FUNCTION Vec3 orientation_reference(const Vec3& p_i, const Vec3& c_a, const Vec3& p_j, const Vec3& c_b) {
  const Vec3 ref = (p_i - c_a) - (p_j - c_b);
  const Real scale = max_abs_coordinate(p_i) + max_abs_coordinate(p_j);
  return norm(ref) > kNormalRoundoff * scale ? ref : c_b - c_a;
}

// Signed distance along n, with n turned to agree with ref.
KOKKOS_INLINE_FUNCTION void orient(FeatureDistance& d, const Vec3& ref) {
  if (dot(d.normal, ref) < Real(0)) d.normal = -d.normal;
  d.distance = dot(d.p_j - d.p_i, d.normal);
}

KOKKOS_INLINE_FUNCTION FeaturePairGeometry mirrored(FeaturePairGeometry g) {
  const Vec3 p = g.contact.p_i;
  g.contact.p_i = g.contact.p_j;
  g.contact.p_j = p;
  g.contact.normal = -g.contact.normal;
  return g;
}

// Loop slot of the vertex of face f (grain g) that p projects onto (both
// sides at that vertex a tie), or -1.
KOKKOS_INLINE_FUNCTION int exact_face_corner(const ShapeTable& t, const GrainPose& g, int f, const Vec3& p) {
  const int n = t.face_loop_begin(f + 1) - t.face_loop_begin(f);
  for (int k = 0; k < n; ++k)
    if (face_side(t, g, f, k, p) == 0 && face_side(t, g, f, k > 0 ? k - 1 : n - 1, p) == 0) return k;
  return -1;
}

// Vertex v (global index) of grain a against face f of grain b: the face-prism
// rule alone.
KOKKOS_INLINE_FUNCTION FeaturePairGeometry vertex_face_prism(const ShapeTable& t, const GrainPose& a,
                                                             const GrainPose& b, int v, int f) {
  const Vec3 p = world_vertex(t, a, v);
  const Vec3 n = world_face_normal(t, b, f);
  const int begin = t.face_loop_begin(f);
  const PointPolygonDistance pp =
      point_polygon_distance(p, n, t.face_loop_begin(f + 1) - begin, WorldLoopVertex{t, b, begin});
  FeaturePairGeometry g;
  g.separation = pp.distance;
  g.contact.p_i = p;
  g.contact.p_j = pp.closest;
  g.contact.normal = -n;
  g.contact.distance = pp.inside ? pp.height : pp.distance;
  g.contact.valid = pp.inside && pp.height > Real(-0.5) * t.face_depth(f);
  return g;
}

// Coincident corners: vertex v of grain a projects exactly onto vertex w of
// face f of grain b, and w projects exactly onto v in a face of a at v that
// counts w as a vertex–face contact. Both V–F and F–V would hold at one point;
// the pair whose vertex is on grain i keeps it.
KOKKOS_INLINE_FUNCTION bool corner_owned_by_other(const ShapeTable& t, const GrainPose& a, const GrainPose& b, int v,
                                                  int f, const Vec3& p) {
  const int slot = exact_face_corner(t, b, f, p);
  if (slot < 0) return false;
  const int w = t.face_loop(t.face_loop_begin(f) + slot);
  const Vec3 q = world_vertex(t, b, w);
  for (int k = t.vertex_face_begin(v); k < t.vertex_face_begin(v + 1); ++k) {
    const int g = t.vertex_faces(k);
    const int corner = exact_face_corner(t, a, g, q);
    if (corner >= 0 && t.face_loop(t.face_loop_begin(g) + corner) == v && vertex_face_prism(t, b, a, w, g).contact.valid)
      return true;
  }
  return false;
}

// Vertex v (global index) of grain a against face f of grain b; vertex_on_i
// says whether a is grain i of the pair (V–F) or grain j (F–V).
KOKKOS_INLINE_FUNCTION FeaturePairGeometry vertex_face(const ShapeTable& t, const GrainPose& a, const GrainPose& b,
                                                       int v, int f, bool vertex_on_i) {
  FeaturePairGeometry g = vertex_face_prism(t, a, b, v, f);
  if (g.contact.valid && !vertex_on_i && corner_owned_by_other(t, a, b, v, f, g.contact.p_i)) g.contact.valid = false;
  return g;
}

// Vertex v of grain a against edge e of grain b.
KOKKOS_INLINE_FUNCTION FeaturePairGeometry vertex_edge(const ShapeTable& t, const GrainPose& a, const GrainPose& b,
                                                       int v, int e) {
  const Vec3 p = world_vertex(t, a, v);
  const Vec3 b0 = world_vertex(t, b, t.edge_vertex(e, 0)), b1 = world_vertex(t, b, t.edge_vertex(e, 1));
  Real s;
  const Vec3 q = b0 + clamp01(dot(p - b0, b1 - b0) / dot(b1 - b0, b1 - b0)) * (b1 - b0);
  const Vec3 ref = orientation_reference(p, a.position, q, b.position);
  FeaturePairGeometry g;
  g.contact = point_segment_distance(p, b0, b1, ref, s);
  g.separation = g.contact.distance;
  orient(g.contact, ref);
  bool rule = !projects_past(p, b0, b1) && !projects_past(p, b1, b0);
  for (int k = 0; k < 2 && rule; ++k) {
    const int f = t.edge_face(e, k);
    if (f >= 0 && !(face_side(t, b, f, t.edge_face_slot(e, k), p) < 0)) rule = false;
  }
  // Defer to an edge at v only where that edge's crossing with e holds (the
  // E–E rule, same call): a vertex at the end of an overlap of parallel or
  // nearly parallel edges keeps its contact.
  for (int k = t.vertex_edge_begin(v); k < t.vertex_edge_begin(v + 1) && rule; ++k) {
    const int ea = t.vertex_edges(k);
    if (crossing_owns(world_vertex(t, a, t.edge_vertex(ea, 0)), world_vertex(t, a, t.edge_vertex(ea, 1)), b0, b1))
      rule = false;
  }
  g.contact.valid = g.contact.valid && rule;
  return g;
}

// Is p in the closed corner, at vertex w, of one of w's faces (grain b)?
KOKKOS_INLINE_FUNCTION bool in_face_corner(const ShapeTable& t, const GrainPose& b, int w, const Vec3& p) {
  for (int k = t.vertex_face_begin(w); k < t.vertex_face_begin(w + 1); ++k) {
    const int f = t.vertex_faces(k), slot = t.vertex_face_slot(k);
    const int n = t.face_loop_begin(f + 1) - t.face_loop_begin(f);
    if (face_side(t, b, f, slot, p) >= 0 && face_side(t, b, f, slot > 0 ? slot - 1 : n - 1, p) >= 0)
      return true;
  }
  return false;
}

// Is p in the cone of vertex w of grain b (behind w along each of w's edges)?
KOKKOS_INLINE_FUNCTION bool in_vertex_cone(const ShapeTable& t, const GrainPose& b, int w, const Vec3& q,
                                           const Vec3& p) {
  for (int k = t.vertex_edge_begin(w); k < t.vertex_edge_begin(w + 1); ++k)
    if (!projects_past(p, q, world_vertex(t, b, other_vertex(t, t.vertex_edges(k), w)))) return false;
  return true;
}

KOKKOS_INLINE_FUNCTION FeaturePairGeometry vertex_vertex(const ShapeTable& t, const GrainPose& a, const GrainPose& b,
                                                         int v, int w) {
  const Vec3 p = world_vertex(t, a, v), q = world_vertex(t, b, w);
  const Vec3 ref = orientation_reference(p, a.position, q, b.position);
  FeaturePairGeometry g;
  g.contact = point_point_distance(p, q, ref);
  g.separation = g.contact.distance;
  orient(g.contact, ref);
  const bool rule = in_vertex_cone(t, b, w, q, p) && in_vertex_cone(t, a, v, p, q) && !in_face_corner(t, b, w, p) &&
                    !in_face_corner(t, a, v, q);
  g.contact.valid = g.contact.valid && rule;
  return g;
}

KOKKOS_INLINE_FUNCTION FeaturePairGeometry edge_edge(const ShapeTable& t, const GrainPose& a, const GrainPose& b,
                                                     int ea, int eb) {
  const Vec3 a0 = world_vertex(t, a, t.edge_vertex(ea, 0)), a1 = world_vertex(t, a, t.edge_vertex(ea, 1));
  const Vec3 b0 = world_vertex(t, b, t.edge_vertex(eb, 0)), b1 = world_vertex(t, b, t.edge_vertex(eb, 1));
  const Vec3 mid_a = Real(0.5) * (a0 + a1), mid_b = Real(0.5) * (b0 + b1);
  const Vec3 u = a1 - a0, w = b1 - b0;
  // Fallback where the closest points meet: the common perpendicular, or for
  // parallel edges the grains' reference direction without its part along u.
  Vec3 ref = orientation_reference(mid_a, a.position, mid_b, b.position);
  const Vec3 perp = cross(u, w);
  const bool parallel = edges_parallel(u, w);
  const Vec3 fallback = parallel ? ref - (dot(ref, u) / dot(u, u)) * u : perp;
  const SegmentSegmentDistance ss = segment_segment_distance(a0, a1, b0, b1, fallback);
  FeaturePairGeometry g;
  g.separation = ss.distance;
  g.contact.p_i = ss.p_i;
  g.contact.p_j = ss.p_j;
  g.contact.valid = ss.valid;
  ref = orientation_reference(ss.p_i, a.position, ss.p_j, b.position);
  // Parallel edges never own a contact: the ends of their overlap do (V–E,
  // E–V, or V–V where two ends coincide), as they do for nearly parallel
  // edges whose crossing rule does not hold.
  g.contact.normal = parallel ? ss.normal : perp / norm(perp);
  const bool rule = !parallel && crossing_owns(a0, a1, b0, b1);
  orient(g.contact, ref);
  g.contact.valid = g.contact.valid && rule;
  return g;
}

// Bounding sphere of edge e of grain g.
KOKKOS_INLINE_FUNCTION void edge_sphere(const ShapeTable& t, const GrainPose& g, int e, Vec3& centre, Real& radius) {
  const Vec3 p = world_vertex(t, g, t.edge_vertex(e, 0)), q = world_vertex(t, g, t.edge_vertex(e, 1));
  centre = Real(0.5) * (p + q);
  radius = Real(0.5) * norm(q - p);
}

KOKKOS_INLINE_FUNCTION bool spheres_within(const Vec3& c1, Real r1, const Vec3& c2, Real r2, Real gap) {
  const Real reach = r1 + r2 + gap;
  return norm2(c2 - c1) <= reach * reach;
}

}  // namespace narrow

// Geometry of listed feature pair `id` between grain i and grain j.
KOKKOS_INLINE_FUNCTION FeaturePairGeometry evaluate_feature_pair(const ShapeTable& t, const GrainPose& gi,
                                                                 const GrainPose& gj, FeaturePairId id) {
  const int fi = feature_pair_i(id), fj = feature_pair_j(id);
  const int vi = t.vertex_begin(gi.shape), vj = t.vertex_begin(gj.shape);
  const int ei = t.edge_begin(gi.shape), ej = t.edge_begin(gj.shape);
  const int si = t.face_begin(gi.shape), sj = t.face_begin(gj.shape);
  switch (feature_pair_kind(id)) {
    case FeatureKind::VertexFace: return narrow::vertex_face(t, gi, gj, vi + fi, sj + fj, true);
    case FeatureKind::FaceVertex: return narrow::mirrored(narrow::vertex_face(t, gj, gi, vj + fj, si + fi, false));
    case FeatureKind::EdgeEdge: return narrow::edge_edge(t, gi, gj, ei + fi, ej + fj);
    case FeatureKind::VertexEdge: return narrow::vertex_edge(t, gi, gj, vi + fi, ej + fj);
    case FeatureKind::EdgeVertex: return narrow::mirrored(narrow::vertex_edge(t, gj, gi, vj + fj, ei + fi));
    case FeatureKind::VertexVertex:
    default: return narrow::vertex_vertex(t, gi, gj, vi + fi, vj + fj);
  }
}

// Counts what a listing does: pairs listed and exact distance tests made.
struct FeaturePairCounter {
  int listed = 0;
  int exact_tests = 0;
  KOKKOS_INLINE_FUNCTION void exact_test() { ++exact_tests; }
  KOKKOS_INLINE_FUNCTION void operator()(FeaturePairId, const FeaturePairGeometry&) { ++listed; }
};

// The listing walk in units: one unit is one feature of grain i (or, for
// F–V, one face of i) with every feature of j it may pair with, and the units
// run in listing order: V–F over i's vertices, F–V over its faces, E–E over
// its edges, V–E over its vertices, E–V over its edges, V–V over its
// vertices. A walk over every unit in order is the whole listing; a team
// gives each lane its own units and keeps the order by a scan.
struct FeaturePairWalk {
  Real cutoff = 0;  // r_i + r_j + margin
  Real Ri = 0, Rj = 0;
  Vec3 ci{0, 0, 0}, cj{0, 0, 0};
  int vi0 = 0, nvi = 0, vj0 = 0, vj1 = 0;
  int ei0 = 0, nei = 0, ej0 = 0, ej1 = 0;
  int fi0 = 0, nfi = 0, fj0 = 0, fj1 = 0;
  bool near = false;  // the cores' bounding spheres within the cutoff: else no unit lists anything

  KOKKOS_INLINE_FUNCTION int units() const { return near ? 3 * nvi + nfi + 2 * nei : 0; }
};

KOKKOS_INLINE_FUNCTION FeaturePairWalk feature_pair_walk(const ShapeTable& t, const GrainPose& gi, const GrainPose& gj,
                                                         Real margin) {
  FeaturePairWalk w;
  w.cutoff = t.sphero_radius(gi.shape) + t.sphero_radius(gj.shape) + margin;
  w.Ri = t.core_radius(gi.shape);
  w.Rj = t.core_radius(gj.shape);
  w.ci = gi.position;
  w.cj = gj.position;
  w.near = narrow::spheres_within(w.ci, w.Ri, w.cj, w.Rj, w.cutoff);
  w.vi0 = t.vertex_begin(gi.shape);
  w.nvi = t.vertex_begin(gi.shape + 1) - w.vi0;
  w.vj0 = t.vertex_begin(gj.shape);
  w.vj1 = t.vertex_begin(gj.shape + 1);
  w.ei0 = t.edge_begin(gi.shape);
  w.nei = t.edge_begin(gi.shape + 1) - w.ei0;
  w.ej0 = t.edge_begin(gj.shape);
  w.ej1 = t.edge_begin(gj.shape + 1);
  w.fi0 = t.face_begin(gi.shape);
  w.nfi = t.face_begin(gi.shape + 1) - w.fi0;
  w.fj0 = t.face_begin(gj.shape);
  w.fj1 = t.face_begin(gj.shape + 1);
  return w;
}

// Unit u (0 <= u < w.units()) of the walk: calls visit(id, geometry) for
// each of its feature pairs within the cutoff, in listing order, and
// visit.exact_test() once per exact feature distance computed.
template <class Visitor>
KOKKOS_INLINE_FUNCTION void walk_feature_pair_unit(const ShapeTable& t, const GrainPose& gi, const GrainPose& gj,
                                                   const FeaturePairWalk& w, int u, Visitor& visit) {
  using namespace narrow;
  const Real cutoff = w.cutoff;
  auto emit = [&](FeatureKind kind, int a, int b, const FeaturePairGeometry& g) {
    visit.exact_test();
    if (g.separation <= cutoff) visit(make_feature_pair_id(kind, a, b), g);
  };
  if (u < w.nvi) {  // V–F: a vertex of i near j's core, faces of j near i's core.
    const int v = w.vi0 + u;
    const Vec3 p = world_vertex(t, gi, v);
    if (!spheres_within(p, 0, w.cj, w.Rj, cutoff)) return;
    for (int f = w.fj0; f < w.fj1; ++f) {
      const Vec3 c = world_face_centre(t, gj, f);
      if (!spheres_within(c, t.face_radius(f), w.ci, w.Ri, cutoff) || !spheres_within(p, 0, c, t.face_radius(f), cutoff))
        continue;
      emit(FeatureKind::VertexFace, v - w.vi0, f - w.fj0, vertex_face(t, gi, gj, v, f, true));
    }
    return;
  }
  u -= w.nvi;
  if (u < w.nfi) {  // F–V.
    const int f = w.fi0 + u;
    const Vec3 c = world_face_centre(t, gi, f);
    if (!spheres_within(c, t.face_radius(f), w.cj, w.Rj, cutoff)) return;
    for (int v = w.vj0; v < w.vj1; ++v) {
      const Vec3 p = world_vertex(t, gj, v);
      if (!spheres_within(p, 0, w.ci, w.Ri, cutoff) || !spheres_within(p, 0, c, t.face_radius(f), cutoff)) continue;
      emit(FeatureKind::FaceVertex, f - w.fi0, v - w.vj0, mirrored(vertex_face(t, gj, gi, v, f, false)));
    }
    return;
  }
  u -= w.nfi;
  if (u < w.nei) {  // E–E.
    const int e = w.ei0 + u;
    Vec3 c;
    Real r;
    edge_sphere(t, gi, e, c, r);
    if (!spheres_within(c, r, w.cj, w.Rj, cutoff)) return;
    for (int k = w.ej0; k < w.ej1; ++k) {
      Vec3 c2;
      Real r2;
      edge_sphere(t, gj, k, c2, r2);
      if (!spheres_within(c2, r2, w.ci, w.Ri, cutoff) || !spheres_within(c, r, c2, r2, cutoff)) continue;
      emit(FeatureKind::EdgeEdge, e - w.ei0, k - w.ej0, edge_edge(t, gi, gj, e, k));
    }
    return;
  }
  u -= w.nei;
  if (u < w.nvi) {  // V–E.
    const int v = w.vi0 + u;
    const Vec3 p = world_vertex(t, gi, v);
    if (!spheres_within(p, 0, w.cj, w.Rj, cutoff)) return;
    for (int k = w.ej0; k < w.ej1; ++k) {
      Vec3 c2;
      Real r2;
      edge_sphere(t, gj, k, c2, r2);
      if (!spheres_within(p, 0, c2, r2, cutoff)) continue;
      emit(FeatureKind::VertexEdge, v - w.vi0, k - w.ej0, vertex_edge(t, gi, gj, v, k));
    }
    return;
  }
  u -= w.nvi;
  if (u < w.nei) {  // E–V.
    const int e = w.ei0 + u;
    Vec3 c;
    Real r;
    edge_sphere(t, gi, e, c, r);
    if (!spheres_within(c, r, w.cj, w.Rj, cutoff)) return;
    for (int v = w.vj0; v < w.vj1; ++v) {
      const Vec3 p = world_vertex(t, gj, v);
      if (!spheres_within(p, 0, c, r, cutoff)) continue;
      emit(FeatureKind::EdgeVertex, e - w.ei0, v - w.vj0, mirrored(vertex_edge(t, gj, gi, v, e)));
    }
    return;
  }
  u -= w.nei;
  {  // V–V.
    const int v = w.vi0 + u;
    const Vec3 p = world_vertex(t, gi, v);
    if (!spheres_within(p, 0, w.cj, w.Rj, cutoff)) return;
    for (int x = w.vj0; x < w.vj1; ++x) {
      const Vec3 q = world_vertex(t, gj, x);
      if (!spheres_within(p, 0, q, 0, cutoff)) continue;
      emit(FeatureKind::VertexVertex, v - w.vi0, x - w.vj0, vertex_vertex(t, gi, gj, v, x));
    }
  }
}

// Lists the feature pairs of grains i and j within r_i + r_j + margin, calling
// visit(id, geometry) in the fixed listing order and visit.exact_test() once
// per exact feature distance computed: every unit of the walk, in order.
template <class Visitor>
KOKKOS_INLINE_FUNCTION void for_each_feature_pair(const ShapeTable& t, const GrainPose& gi, const GrainPose& gj,
                                                  Real margin, Visitor& visit) {
  const FeaturePairWalk w = feature_pair_walk(t, gi, gj, margin);
  const int n = w.units();
  for (int u = 0; u < n; ++u) walk_feature_pair_unit(t, gi, gj, w, u, visit);
}

KOKKOS_INLINE_FUNCTION FeaturePairCounter count_feature_pairs(const ShapeTable& t, const GrainPose& gi,
                                                              const GrainPose& gj, Real margin) {
  FeaturePairCounter counter;
  for_each_feature_pair(t, gi, gj, margin, counter);
  return counter;
}

}  // namespace talus
