// Mass properties of dilated solids: closed forms (sphere, rounded box),
// rotation/translation covariance, Monte-Carlo check for general cores.
#include <kernels/constants.hpp>
#include "core/mass_properties.hpp"

#include "point_distance.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using talus::core::MassProperties;
using talus::core::Shape;

namespace {

using talus::kPi;

double rounded_box_volume(double a, double b, double c, double r) {
  return a * b * c + 2 * r * (a * b + b * c + c * a) + kPi * r * r * (a + b + c) + 4.0 / 3.0 * kPi * r * r * r;
}

// I_xx of the rounded box (core a x b x c along x, y, z, centred), summed
// piece by piece from textbook moments: box, 6 slabs, 12 quarter cylinders
// (quarter disc: area pi r^2/4, int u = r^3/3, int u^2 = pi r^4/16), 8 eighth
// balls (volume pi r^3/6, int u = pi r^4/16, int u^2 = pi r^5/30).
double rounded_box_ixx(double a, double b, double c, double r) {
  const double hb = b / 2, hc = c / 2;
  double I = a * b * c * (b * b + c * c) / 12.0;
  I += 2 * (r * b * c) * (b * b + c * c) / 12.0;                             // +-x slabs
  I += 2 * (a * r * c) * ((r * r + c * c) / 12.0 + std::pow(hb + r / 2, 2));  // +-y slabs
  I += 2 * (a * b * r) * ((b * b + r * r) / 12.0 + std::pow(hc + r / 2, 2));  // +-z slabs
  const double qa = kPi * r * r / 4, q1 = r * r * r / 3, q2 = kPi * std::pow(r, 4) / 16;
  I += 4 * a * (qa * (hb * hb + hc * hc) + b * q1 + c * q1 + 2 * q2);  // edges along x
  I += 4 * (qa * b * b * b / 12 + b * (qa * hc * hc + c * q1 + q2));                           // edges along y
  I += 4 * (qa * c * c * c / 12 + c * (qa * hb * hb + b * q1 + q2));                           // edges along z
  const double ev = kPi * r * r * r / 6, e1 = kPi * std::pow(r, 4) / 16, e2 = kPi * std::pow(r, 5) / 30;
  I += 8 * (ev * (hb * hb + hc * hc) + b * e1 + c * e1 + 2 * e2);
  return I;
}

Eigen::Quaterniond test_rotation() {
  return Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()) *
                            Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitX()));
}

Shape transformed(Shape s, const Eigen::Quaterniond& q, const Eigen::Vector3d& t) {
  for (auto& v : s.vertices) v = q * v + t;
  for (auto& f : s.faces) {
    f.normal = q * f.normal;
    f.offset += f.normal.dot(t);
  }
  return s;
}

}  // namespace

TEST(MassProperties, SphereClosedForm) {
  const double r = 0.37;
  const MassProperties p = talus::core::compute_mass_properties(talus::core::make_sphere_shape(r, {1, -2, 3}));
  const double v = 4.0 / 3.0 * kPi * r * r * r;
  EXPECT_NEAR(p.volume, v, 1e-15 * v);
  EXPECT_NEAR((p.centre - Eigen::Vector3d(1, -2, 3)).norm(), 0.0, 1e-14);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.principal_moments[i], 0.4 * v * r * r, 1e-13 * v * r * r);
}

TEST(MassProperties, RoundedBoxVolumeCentreAndInertiaExact) {
  const double a = 1.0, b = 2.0, c = 3.0;
  for (const double r : {0.0, 0.1, 0.5, 2.0}) {
    const Eigen::Vector3d shift(0.3, -0.2, 5.0);
    const Shape s = transformed(talus::core::make_box_shape(a, b, c, r), Eigen::Quaterniond::Identity(), shift);
    const MassProperties p = talus::core::compute_mass_properties(s);
    const double v = rounded_box_volume(a, b, c, r);
    EXPECT_NEAR(p.volume, v, 1e-12 * v) << "r = " << r;
    EXPECT_NEAR((p.centre - shift).norm(), 0.0, 1e-12) << "r = " << r;
    const Eigen::Vector3d exact(rounded_box_ixx(a, b, c, r), rounded_box_ixx(b, c, a, r), rounded_box_ixx(c, a, b, r));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(p.inertia(i, i), exact[i], 1e-12 * exact[i]) << "r = " << r;
    EXPECT_NEAR(std::abs(p.inertia(0, 1)) + std::abs(p.inertia(0, 2)) + std::abs(p.inertia(1, 2)), 0.0,
                1e-12 * exact.maxCoeff());
  }
}

TEST(MassProperties, RotatedBoxPrincipalAxesRecovered) {
  const double r = 0.2;
  const Eigen::Quaterniond q = test_rotation();
  const Eigen::Vector3d t(1.0, 2.0, -3.0);
  const Shape world = transformed(talus::core::make_box_shape(1.0, 2.0, 3.0, r), q, t);
  const MassProperties p = talus::core::compute_mass_properties(world);
  const Eigen::Vector3d exact(rounded_box_ixx(1, 2, 3, r), rounded_box_ixx(2, 3, 1, r), rounded_box_ixx(3, 1, 2, r));
  // Ascending moments: I_zz < I_yy < I_xx for a 1 x 2 x 3 box.
  EXPECT_NEAR(p.principal_moments[0], exact[2], 1e-12 * exact[0]);
  EXPECT_NEAR(p.principal_moments[1], exact[1], 1e-12 * exact[0]);
  EXPECT_NEAR(p.principal_moments[2], exact[0], 1e-12 * exact[0]);
  const Eigen::Matrix3d R = q.toRotationMatrix();
  // Principal axis k is the box's z, y, x axis (up to sign) rotated by q.
  EXPECT_NEAR(std::abs(p.principal_axes.col(0).dot(R.col(2))), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(p.principal_axes.col(1).dot(R.col(1))), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(p.principal_axes.col(2).dot(R.col(0))), 1.0, 1e-12);
  EXPECT_NEAR(p.principal_axes.determinant(), 1.0, 1e-12);
  EXPECT_NEAR((p.centre - t).norm(), 0.0, 1e-12);
}

TEST(MassProperties, BodyFrameShapePlacesBackOntoTheWorldShape) {
  const Eigen::Quaterniond q = test_rotation();
  const Shape world = transformed(talus::core::make_box_shape(1.0, 2.0, 3.0, 0.2), q, {1.0, 2.0, -3.0});
  const talus::core::BodyFrameShape body = talus::core::to_body_frame(world);
  ASSERT_EQ(body.shape.vertices.size(), world.vertices.size());
  for (std::size_t i = 0; i < world.vertices.size(); ++i)
    EXPECT_NEAR((body.orientation * body.shape.vertices[i] + body.position - world.vertices[i]).norm(), 0.0, 1e-12);
  for (std::size_t f = 0; f < world.faces.size(); ++f) {
    EXPECT_NEAR((body.orientation * body.shape.faces[f].normal - world.faces[f].normal).norm(), 0.0, 1e-12);
  }
  EXPECT_NO_THROW(talus::core::validate_shape(body.shape));
  // In the body frame the centre is the origin and the inertia is diagonal.
  const MassProperties again = talus::core::compute_mass_properties(body.shape);
  EXPECT_NEAR(again.centre.norm(), 0.0, 1e-12);
  const double scale = again.inertia.norm();
  EXPECT_NEAR(std::abs(again.inertia(0, 1)) + std::abs(again.inertia(0, 2)) + std::abs(again.inertia(1, 2)), 0.0,
              1e-12 * scale);
  EXPECT_NEAR((again.inertia.diagonal() - body.mass.principal_moments).norm(), 0.0, 1e-12 * scale);
  EXPECT_NEAR(body.orientation.norm(), 1.0, 1e-15);
}

TEST(MassProperties, GeneralCoreMatchesMonteCarloToHalfAPercent) {
  std::mt19937_64 rng(2024);
  auto u01 = [&] { return (rng() >> 11) * 0x1.0p-53; };
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 25; ++i) {
    Eigen::Vector3d p(2 * u01() - 1, 2 * u01() - 1, 2 * u01() - 1);
    pts.push_back(Eigen::Vector3d(1.0, 0.7, 0.5).cwiseProduct(p.normalized()) + Eigen::Vector3d(0.2, 0.0, 0.1));
  }
  const double r = 0.25;
  const Shape s = talus::core::make_hull_shape(pts, r);
  const MassProperties p = talus::core::compute_mass_properties(s);

  Eigen::Vector3d lo = s.vertices[0], hi = s.vertices[0];
  for (const auto& v : s.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  lo.array() -= r;
  hi.array() += r;
  const Eigen::Vector3d ext = hi - lo;
  const double box = ext.prod();
  // Stratified sampling: one uniform point per cell of an n^3 grid.
  const int n = 110;
  double hits = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d x = lo + ext.cwiseProduct(Eigen::Vector3d(i + u01(), j + u01(), k + u01()) / n);
        if (talus::core::testing::distance_to_core(s, x) <= r) {
          hits += 1;
          first += x;
          second += x * x.transpose();
        }
      }
  const double w = box / (double(n) * n * n);
  const double vol = hits * w;
  const Eigen::Vector3d centre = first / hits;
  const Eigen::Matrix3d cov = second * w - vol * centre * centre.transpose();
  const Eigen::Matrix3d inertia = cov.trace() * Eigen::Matrix3d::Identity() - cov;
  EXPECT_NEAR(vol, p.volume, 0.005 * p.volume);
  const double size = std::cbrt(p.volume);
  EXPECT_NEAR((centre - p.centre).norm(), 0.0, 0.005 * size);
  EXPECT_NEAR((inertia - p.inertia).norm(), 0.0, 0.005 * p.inertia.norm());
  RecordProperty("mc_volume_rel_error", std::to_string(std::abs(vol / p.volume - 1)));
  std::printf("MC vs exact: volume %.3e, centre %.3e (of size), inertia %.3e (relative)\n", vol / p.volume - 1,
              (centre - p.centre).norm() / size, (inertia - p.inertia).norm() / p.inertia.norm());
}

TEST(MassProperties, SteinerPolynomialInR) {
  // V(r) = V0 + S r + M r^2 + 4/3 pi r^3 for any convex core: fit-free check of
  // the pieces: slabs give S (surface area), wedges M (mean-width term), vertex
  // sectors sum to the ball.
  std::vector<Eigen::Vector3d> pts = {{0, 0, 0}, {2, 0, 0}, {0, 1, 0}, {0.3, 0.2, 1.5}, {1.2, 0.9, 0.8}};
  const Shape s0 = talus::core::make_hull_shape(pts, 0.0);
  const double v0 = talus::core::compute_mass_properties(s0).volume;
  double area = 0.0, mean_width = 0.0;
  for (const auto& f : s0.faces) {
    for (std::size_t i = 1; i + 1 < f.loop.size(); ++i)
      area += 0.5 * (s0.vertices[f.loop[i]] - s0.vertices[f.loop[0]])
                        .cross(s0.vertices[f.loop[i + 1]] - s0.vertices[f.loop[0]])
                        .norm();
  }
  for (const auto& e : s0.edges) {
    std::vector<Eigen::Vector3d> normals;
    for (const auto& f : s0.faces)
      for (std::size_t i = 0; i < f.loop.size(); ++i) {
        const int a = f.loop[i], b = f.loop[(i + 1) % f.loop.size()];
        if ((a == e[0] && b == e[1]) || (a == e[1] && b == e[0])) normals.push_back(f.normal);
      }
    ASSERT_EQ(normals.size(), 2u);
    mean_width += 0.5 * std::acos(normals[0].dot(normals[1])) * (s0.vertices[e[0]] - s0.vertices[e[1]]).norm();
  }
  for (const double r : {0.05, 0.3, 1.0}) {
    Shape s = s0;
    s.sphero_radius = r;
    const double expect = v0 + area * r + mean_width * r * r + 4.0 / 3.0 * kPi * r * r * r;
    EXPECT_NEAR(talus::core::compute_mass_properties(s).volume, expect, 1e-12 * expect);
  }
}
