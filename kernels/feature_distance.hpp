#pragma once
// Exact distances between core features, world frame, device functions.
//
// Every function returns the closest points p_i (on the first feature) and p_j
// (on the second), a distance, a unit normal from the first feature towards the
// second, and a validity flag. Conventions:
//  * Normals are never NaN. Where p_j - p_i is too short to give a direction
//    (below kNormalRoundoff times the coordinates' size) the caller's fallback
//    direction is used; if that is zero too, valid = false.
//  * Point to plane and point to face heights are SIGNED (negative behind the
//    plane) and their normal is the plane's outward normal, not p_j - p_i, so a
//    vertex pushed through a face plane keeps its direction (no flip).
//  * Point to convex polygon (vertex–face): p_j is the closest point of the
//    closed polygon. valid = the vertex's projection on the face plane lies in
//    the CLOSED polygon (every side test >= 0, see polygon_side). Only then is
//    the pair a vertex–face contact; otherwise the contact belongs to an edge or
//    vertex feature pair (rules in feature_pairs.hpp), so the same region is
//    never counted twice.
//  * Segment to segment (edge–edge): closed segments, clamped parameters s, t in
//    [0, 1]. Edges whose sine of angle is below kParallelSine are treated as
//    parallel (a tolerance relative to the edge lengths, not an absolute one):
//    the closest point on the first edge is the MIDPOINT of the overlap of the
//    two edges' projections, so the closest points do not run to one end, and
//    exactly parallel and nearly parallel (1e-9 rad) edges give the same answer.
//    Disjoint parallel edges give their nearest endpoints. An edge shorter than
//    kDegenerateLength times the other is treated as the point at its middle.
//    (This is the distance used for listing; the contacts of parallel edges
//    are the two ends of the overlap, feature_pairs.hpp.)
#include <kernels/compat.hpp>
#include <kernels/config.hpp>
#include <kernels/vec3.hpp>

namespace talus {

// Edges with sin(angle) below this are parallel: the line–line solution is
// ill-conditioned there (it moves by L / sin per unit of noise) and the
// distance differs from the parallel one by at most kParallelSine * L.
inline constexpr Real kParallelSine = 1e-6;
// An edge shorter than this times the longer edge is a point.
inline constexpr Real kDegenerateLength = 1e-12;
// A separation below this times the coordinates' magnitude has no direction.
inline constexpr Real kNormalRoundoff = 1e-13;

struct FeatureDistance {
  Vec3 p_i, p_j;
  Vec3 normal;    // unit, from the first feature towards the second
  Real distance;  // |p_j - p_i|, or the signed height for planes and faces
  bool valid;
};

struct SegmentSegmentDistance {
  Vec3 p_i, p_j;
  Vec3 normal;
  Real distance;
  Real s, t;      // p_i = a0 + s (a1 - a0), p_j = b0 + t (b1 - b0)
  bool parallel;  // within kParallelSine
  bool overlap;   // parallel, projections overlap by more than kTieTolerance * |a1 - a0|
  bool valid;
};

struct PointPolygonDistance {
  Vec3 closest;   // closest point of the closed polygon
  Real height;    // signed height of the point over the face plane
  Real distance;  // |point - closest| >= 0
  bool inside;    // projection in the closed polygon
};

KOKKOS_INLINE_FUNCTION Real max_abs_coordinate(const Vec3& a) {
  const Real x = compat::fabs(a.x), y = compat::fabs(a.y), z = compat::fabs(a.z);
  return x > y ? (x > z ? x : z) : (y > z ? y : z);
}

KOKKOS_INLINE_FUNCTION Real clamp01(Real x) { return x < Real(0) ? Real(0) : (x > Real(1) ? Real(1) : x); }

// Unit vector of d, or of fallback where d is below the roundoff of points of
// magnitude `scale`; ok = false where neither gives a direction.
KOKKOS_INLINE_FUNCTION Vec3 unit_or_fallback(const Vec3& d, Real scale, const Vec3& fallback, bool& ok) {
  const Real len = norm(d);
  if (len > kNormalRoundoff * scale && len > Real(0)) {
    ok = true;
    return d / len;
  }
  const Real flen = norm(fallback);
  ok = flen > Real(0);
  return ok ? fallback / flen : Vec3{0, 0, 0};
}

// Ties: a point within kTieTolerance times the feature size of a region
// boundary is ON the boundary (predicates below return 0 / the tie value), so
// configurations that are exact ties in one frame (aligned cubes) stay ties
// when turned into another, where roundoff would otherwise split them.
inline constexpr Real kTieTolerance = 1e-10;

// The one side predicate of a polygon side q0 -> q1 on a face of outward unit
// normal n: +1 where p is on the interior side (left, seen from outside), -1
// outside, 0 on the side's line (within kTieTolerance |q1 - q0|). Vertex–face,
// vertex–edge and vertex–vertex rules all call it, with the same arguments,
// so their decisions at a shared boundary are exact complements.
KOKKOS_INLINE_FUNCTION int polygon_side(const Vec3& q0, const Vec3& q1, const Vec3& n, const Vec3& p) {
  const Vec3 e = q1 - q0;
  const Real side = dot(cross(e, p - q0), n);
  const Real tie = kTieTolerance * dot(e, e);
  return side > tie ? 1 : (side < -tie ? -1 : 0);
}

// Edges of directions u and w are parallel (sign-independent, bitwise
// symmetric in u -> -u, w -> -w and in u <-> w: the feature-pair rules ask it
// for (edge of i, edge of j) and for (edge of j, edge of i) and must agree).
KOKKOS_INLINE_FUNCTION bool edges_parallel(const Vec3& u, const Vec3& w) {
  const Real A = dot(u, u), E = dot(w, w), B = dot(u, w);
  const Real AE = A * E;
  return AE - B * B <= kParallelSine * kParallelSine * AE;
}

// Vertex–vertex: sphere–sphere between two points.
KOKKOS_INLINE_FUNCTION FeatureDistance point_point_distance(const Vec3& p, const Vec3& q, const Vec3& fallback) {
  FeatureDistance r;
  r.p_i = p;
  r.p_j = q;
  r.distance = norm(q - p);
  r.normal = unit_or_fallback(q - p, max_abs_coordinate(p) + max_abs_coordinate(q), fallback, r.valid);
  return r;
}

// Point to closed segment a -> b: t the clamped parameter of the closest point.
KOKKOS_INLINE_FUNCTION FeatureDistance point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b,
                                                             const Vec3& fallback, Real& t) {
  const Vec3 w = b - a;
  const Real E = dot(w, w);
  t = E > Real(0) ? clamp01(dot(p - a, w) / E) : Real(0.5);
  return point_point_distance(p, a + t * w, fallback);
}

// Point to convex polygon. loop_vertex(k), k in [0, n), gives the polygon's
// vertices counter-clockwise seen along -normal (from outside); normal is the
// face's outward unit normal.
template <class LoopVertex>
KOKKOS_INLINE_FUNCTION PointPolygonDistance point_polygon_distance(const Vec3& p, const Vec3& normal, int n,
                                                                   const LoopVertex& loop_vertex) {
  PointPolygonDistance r;
  const Vec3 q0 = loop_vertex(0);
  r.height = dot(normal, p - q0);
  r.inside = true;
  Vec3 prev = q0;
  for (int k = 0; k < n; ++k) {
    const Vec3 next = loop_vertex(k + 1 < n ? k + 1 : 0);
    if (polygon_side(prev, next, normal, p) < 0) r.inside = false;
    prev = next;
  }
  if (r.inside) {
    r.closest = p - r.height * normal;
    r.distance = compat::fabs(r.height);
    return r;
  }
  // Outside: nearest point of the boundary. First strictly smaller distance
  // wins, in loop order, so ties resolve the same way everywhere.
  Real best = -1;
  prev = q0;
  for (int k = 0; k < n; ++k) {
    const Vec3 next = loop_vertex(k + 1 < n ? k + 1 : 0);
    const Vec3 w = next - prev;
    const Real E = dot(w, w);
    const Real t = E > Real(0) ? clamp01(dot(p - prev, w) / E) : Real(0);
    const Vec3 c = prev + t * w;
    const Real d2 = norm2(p - c);
    if (best < Real(0) || d2 < best) {
      best = d2;
      r.closest = c;
    }
    prev = next;
  }
  r.distance = compat::sqrt(best);
  return r;
}

// Segment a0 -> a1 to segment b0 -> b1 (closed). fallback: direction from the
// first edge to the second used where the closest points coincide.
KOKKOS_INLINE_FUNCTION SegmentSegmentDistance segment_segment_distance(const Vec3& a0, const Vec3& a1, const Vec3& b0,
                                                                       const Vec3& b1, const Vec3& fallback) {
  SegmentSegmentDistance r;
  const Vec3 u = a1 - a0, w = b1 - b0, d0 = a0 - b0;
  const Real A = dot(u, u), E = dot(w, w), B = dot(u, w), C = dot(u, d0), F = dot(w, d0);
  const Real longest = A > E ? A : E;
  const bool point_a = A <= kDegenerateLength * kDegenerateLength * longest;
  const bool point_b = E <= kDegenerateLength * kDegenerateLength * longest;
  r.parallel = false;
  r.overlap = false;
  if (point_a && point_b) {  // both edges are points (or coincident endpoints)
    r.s = r.t = Real(0.5);
  } else if (point_a) {
    r.s = Real(0.5);
    r.t = clamp01(dot(a0 + r.s * u - b0, w) / E);
  } else if (point_b) {
    r.t = Real(0.5);
    r.s = clamp01(dot(b0 + r.t * w - a0, u) / A);
  } else if (edges_parallel(u, w)) {
    r.parallel = true;
    // Parameters of b's endpoints along a; overlap [lo, hi] of the two.
    const Real tb0 = dot(b0 - a0, u) / A, tb1 = dot(b1 - a0, u) / A;
    const Real tmin = tb0 < tb1 ? tb0 : tb1, tmax = tb0 < tb1 ? tb1 : tb0;
    const Real lo = tmin > Real(0) ? tmin : Real(0), hi = tmax < Real(1) ? tmax : Real(1);
    if (lo <= hi) {
      r.s = Real(0.5) * (lo + hi);
      r.overlap = hi - lo > kTieTolerance;
    } else {
      r.s = tmax < Real(0) ? Real(0) : Real(1);  // b lies before a0, or beyond a1
    }
    r.t = clamp01(dot(a0 + r.s * u - b0, w) / E);
  } else {
    const Real D = A * E - B * B;
    r.s = clamp01((B * F - C * E) / D);
    r.t = (B * r.s + F) / E;
    if (r.t < Real(0)) {
      r.t = Real(0);
      r.s = clamp01(-C / A);
    } else if (r.t > Real(1)) {
      r.t = Real(1);
      r.s = clamp01((B - C) / A);
    }
  }
  r.p_i = a0 + r.s * u;
  r.p_j = b0 + r.t * w;
  r.distance = norm(r.p_j - r.p_i);
  const Real scale = max_abs_coordinate(a0) + max_abs_coordinate(a1) + max_abs_coordinate(b0) + max_abs_coordinate(b1);
  r.normal = unit_or_fallback(r.p_j - r.p_i, scale, fallback, r.valid);
  return r;
}

}  // namespace talus
