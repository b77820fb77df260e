#pragma once
// The contact of one listed feature pair: the narrow phase's exclusive rule
// and distance (feature_pairs.hpp), the contact geometry
// (polyhedral_contact.hpp), and the test that a negative core distance is a
// real interpenetration.
#include <kernels/feature_pairs.hpp>
#include <kernels/polyhedral_contact.hpp>
#include <kernels/shape_table.hpp>

namespace talus {

// Is world point p inside (or on) the core of grain g: behind every face plane?
// Point and segment cores have no faces and contain no outside point.
KOKKOS_INLINE_FUNCTION bool inside_core(const ShapeTable& t, const GrainPose& g, const Vec3& p) {
  const int f0 = t.face_begin(g.shape), f1 = t.face_begin(g.shape + 1);
  if (f0 == f1) return false;
  const Vec3 b = rotate_inverse(g.orientation, p - g.position);
  for (int f = f0; f < f1; ++f)
    if (dot(t.face_normal(f), b) > t.face_offset(f)) return false;
  return true;
}

// Contact geometry of one listed feature pair; overlap <= 0 where the pair
// does not own a contact (its exclusive rule fails) or does not touch.
//
// A negative core distance (the feature of j behind the feature of i along
// n) is a contact only where the cores really interpenetrate there: one of
// the two closest points lies inside the other grain's core. Without this
// test a vertex just outside a slanted side face of a Voronoi core, but
// behind the plane of a neighbouring face whose inward prism it lies in
// (within face_depth / 2), is taken as a contact of overlap ~ r_i + r_j + |d|.
// `separation` receives the distance between the closed features.
KOKKOS_INLINE_FUNCTION PolyhedralContactGeometry feature_pair_contact(const ShapeTable& t, const GrainPose& gi,
                                                                      const GrainPose& gj, FeaturePairId id,
                                                                      Real& separation) {
  const FeaturePairGeometry g = evaluate_feature_pair(t, gi, gj, id);
  separation = g.separation;
  PolyhedralContactGeometry c =
      polyhedral_contact_geometry(g.contact, t.sphero_radius(gi.shape), t.sphero_radius(gj.shape));
  bool owns = g.contact.valid;
  if (owns && g.contact.distance < Real(0))
    owns = inside_core(t, gj, g.contact.p_i) || inside_core(t, gi, g.contact.p_j);
  if (!owns) c.overlap = 0;
  return c;
}

KOKKOS_INLINE_FUNCTION PolyhedralContactGeometry feature_pair_contact(const ShapeTable& t, const GrainPose& gi,
                                                                      const GrainPose& gj, FeaturePairId id) {
  Real separation;
  return feature_pair_contact(t, gi, gj, id, separation);
}

}  // namespace talus
