#pragma once
// Shapes and device launchers shared by the narrow-phase suites. Every kernel
// runs on the default execution space (free functions: nvcc refuses device
// lambdas in TEST bodies).
#include <kernels/constants.hpp>
#include <cmath>
#include <utility>
#include <vector>

#include <kernels/config.hpp>
#include <kernels/feature_pairs.hpp>
#include <kernels/polyhedral/listing.hpp>
#include <kernels/polyhedral_contact.hpp>
#include <kernels/shape_table.hpp>
#include <kernels/vec3.hpp>

namespace narrow_test {

using talus::Quat;
using talus::Real;
using talus::Vec3;

// Cube core of side `side` centred at the origin. Vertex k has coordinate
// +side/2 along x, y, z where bit 0, 1, 2 of k is set. Loops counter-clockwise
// seen from outside.
inline talus::ShapeCoreInput cube_core(Real side, Real sphero_radius) {
  talus::ShapeCoreInput c;
  const Real h = side / 2;
  for (int k = 0; k < 8; ++k) c.vertices.push_back({(k & 1) ? h : -h, (k & 2) ? h : -h, (k & 4) ? h : -h});
  for (int k = 0; k < 8; ++k)
    for (int bit = 1; bit < 8; bit <<= 1)
      if (!(k & bit)) c.edges.push_back({k, k | bit});
  c.faces = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  c.sphero_radius = sphero_radius;
  return c;
}

inline talus::ShapeCoreInput point_core(Real sphero_radius) {
  talus::ShapeCoreInput c;
  c.vertices = {{0, 0, 0}};
  c.sphero_radius = sphero_radius;
  return c;
}

inline Quat axis_angle(Vec3 axis, Real angle) {
  const Real n = std::sqrt(talus::dot(axis, axis));
  const Real s = std::sin(angle / 2) / n;
  return {std::cos(angle / 2), s * axis.x, s * axis.y, s * axis.z};
}

inline const Quat kIdentity{1, 0, 0, 0};
using talus::kPi;

struct ListedPair {
  talus::FeaturePairId id;
  talus::FeaturePairGeometry geometry;
  talus::PolyhedralContactGeometry contact;  // from the pair's geometry and the radii
};

struct Listing {
  std::vector<ListedPair> pairs;
  int exact_tests = 0;
};

// Count pass, fill pass and evaluation of one grain pair, all on the device.
inline Listing list_on_device(const talus::ShapeTable& table, const talus::GrainPose& gi, const talus::GrainPose& gj,
                              Real margin) {
  talus::DeviceView<int[2]> counts("counts");
  Kokkos::parallel_for(
      "narrow.count", Kokkos::RangePolicy<talus::ExecSpace>(0, 1), KOKKOS_LAMBDA(const int) {
        const talus::FeaturePairCounter c = talus::count_feature_pairs(table, gi, gj, margin);
        counts(0) = c.listed;
        counts(1) = c.exact_tests;
      });
  auto counts_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), counts);
  const int n = counts_h(0);
  talus::DeviceView<talus::FeaturePairId*> ids("ids", n);
  talus::DeviceView<talus::FeaturePairGeometry*> geometry("geometry", n);
  talus::DeviceView<talus::PolyhedralContactGeometry*> contact("contact", n);
  talus::DeviceView<int*> pair_of("pair_of", n);
  talus::DeviceView<Real*> clearance("clearance", n);
  Kokkos::parallel_for(
      "narrow.fill", Kokkos::RangePolicy<talus::ExecSpace>(0, 1), KOKKOS_LAMBDA(const int) {
        talus::polyhedral::FeaturePairListWriter writer{ids, pair_of, clearance, 0, 0, 0};
        talus::for_each_feature_pair(table, gi, gj, margin, writer);
      });
  Kokkos::parallel_for(
      "narrow.evaluate", Kokkos::RangePolicy<talus::ExecSpace>(0, n),
      KOKKOS_LAMBDA(const int k) {
        geometry(k) = talus::evaluate_feature_pair(table, gi, gj, ids(k));
        contact(k) = talus::polyhedral_contact_geometry(geometry(k).contact, table.sphero_radius(gi.shape),
                                                        table.sphero_radius(gj.shape));
      });
  auto ids_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), ids);
  auto geometry_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), geometry);
  auto contact_h = Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), contact);
  Listing out;
  out.exact_tests = counts_h(1);
  for (int k = 0; k < n; ++k) out.pairs.push_back({ids_h(k), geometry_h(k), contact_h(k)});
  return out;
}

// The contacts of a listing: valid rule and positive overlap, with geometry.
struct Contact {
  talus::FeaturePairId id;
  talus::PolyhedralContactGeometry geometry;
};

inline std::vector<Contact> active_contacts(const Listing& listing) {
  std::vector<Contact> out;
  for (const ListedPair& p : listing.pairs)
    if (p.geometry.contact.valid && p.contact.overlap > 0) out.push_back({p.id, p.contact});
  return out;
}

// contact_point_offset on the device.
inline Real contact_point_offset_on_device(Real r_i, Real r_j, Real d) {
  talus::DeviceView<Real[1]> out("offset");
  Kokkos::parallel_for(
      "narrow.offset", Kokkos::RangePolicy<talus::ExecSpace>(0, 1),
      KOKKOS_LAMBDA(const int) { out(0) = talus::contact_point_offset(r_i, r_j, d); });
  return Kokkos::create_mirror_view_and_copy(Kokkos::HostSpace(), out)(0);
}

}  // namespace narrow_test
