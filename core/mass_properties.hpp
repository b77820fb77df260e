#pragma once
// Mass properties of the dilated solid (core polyhedron + sphere of radius r),
// unit density, computed exactly by decomposing the Minkowski sum into
// disjoint pieces with closed-form moments:
//   core polyhedron          tetrahedra from an interior point to face fans;
//   face slabs               face polygon swept r along its outward normal;
//   edge wedges              cylinder sector of radius r about the edge, of
//                            angle = exterior dihedral angle (acute angle
//                            between the two face normals);
//   vertex sectors           ball sector of radius r over the vertex's normal
//                            cone (spherical polygon of the incident face
//                            normals; solid angle = 2 pi - sum of face angles
//                            at the vertex; the sectors sum to 4/3 pi r^3).
// The moments of a spherical polygon come from the divergence theorem over
// its cone (flat fan sides of known area and centroid), so every piece is
// exact up to round-off; no quadrature error term.
#include "core/shape.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace talus::core {

struct MassProperties {
  double volume = 0.0;                                      // m^3 (= mass at unit density)
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();         // centre of mass
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();        // about the centre, unit density
  Eigen::Vector3d principal_moments = Eigen::Vector3d::Zero();  // ascending
  Eigen::Matrix3d principal_axes = Eigen::Matrix3d::Identity(); // columns, right-handed (det +1)
};

// Volume, first and second moments (unit density) of the dilated solid about
// the origin of the shape's coordinates, for the pieces listed above.
struct SolidMoments {
  double volume = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();   // integral of x
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  // integral of x x^T
};
// Throws std::invalid_argument if the shape breaks the layout contract.
SolidMoments dilated_moments(const Shape& shape);

MassProperties compute_mass_properties(const Shape& shape);

// The shape moved to its body frame: origin at the centre of mass, axes along
// the principal axes (ascending moments). The body-to-world placement is
// x_world = position + orientation * x_body.
struct BodyFrameShape {
  Shape shape;                       // in the body frame
  Eigen::Vector3d position;          // world centre of mass
  Eigen::Quaterniond orientation;    // body -> world rotation, unit, w >= 0; read it as
                                     // .w(), .x(), .y(), .z() (Eigen's coeffs() is x, y, z, w)
  MassProperties mass;               // in the body frame: centre 0, inertia diagonal
};
BodyFrameShape to_body_frame(const Shape& shape);

}  // namespace talus::core
