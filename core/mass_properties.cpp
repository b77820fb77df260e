#include "core/mass_properties.hpp"

#include <kernels/constants.hpp>

#include <Eigen/Eigenvalues>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace talus::core {
namespace {


Eigen::Matrix3d outer(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a * b.transpose(); }

// Moments of the ball sector {v + s u : 0 <= s <= r, u in cone}, given the
// cone's solid angle and unit-sphere moments U1 = int u dOmega,
// U2 = int u u^T dOmega.
void add_sector(SolidMoments& m, const Eigen::Vector3d& v, double r, double omega, const Eigen::Vector3d& u1,
                const Eigen::Matrix3d& u2) {
  const double r3 = r * r * r;
  const double vol = omega * r3 / 3.0;
  const Eigen::Vector3d rel_first = 0.25 * r3 * r * u1;
  const Eigen::Matrix3d rel_second = 0.2 * r3 * r * r * u2;
  m.volume += vol;
  m.first += vol * v + rel_first;
  m.second += vol * outer(v, v) + outer(v, rel_first) + outer(rel_first, v) + rel_second;
}

// dilated_moments for a shape already validated.
SolidMoments moments_of_valid_shape(const Shape& shape) {
  const double r = shape.sphero_radius;
  SolidMoments m;
  if (shape.is_sphere()) {
    add_sector(m, shape.vertices[0], r, 4.0 * kPi, Eigen::Vector3d::Zero(),
               (4.0 * kPi / 3.0) * Eigen::Matrix3d::Identity());
    return m;
  }
  Eigen::Vector3d apex = Eigen::Vector3d::Zero();
  for (const auto& v : shape.vertices) apex += v;
  apex /= static_cast<double>(shape.vertices.size());

  // Per face: area, first and second area moments (fan triangulation from the
  // first loop vertex; exact for a planar polygon).
  const std::size_t nf = shape.faces.size();
  for (std::size_t f = 0; f < nf; ++f) {
    const Face& face = shape.faces[f];
    const Eigen::Vector3d& a = shape.vertices[face.loop[0]];
    double area = 0.0;
    Eigen::Vector3d m1 = Eigen::Vector3d::Zero();
    Eigen::Matrix3d m2 = Eigen::Matrix3d::Zero();
    for (std::size_t i = 1; i + 1 < face.loop.size(); ++i) {
      const Eigen::Vector3d& b = shape.vertices[face.loop[i]];
      const Eigen::Vector3d& c = shape.vertices[face.loop[i + 1]];
      const double tri = 0.5 * (b - a).cross(c - a).dot(face.normal);
      const Eigen::Vector3d sum = a + b + c;
      area += tri;
      m1 += tri * sum / 3.0;
      m2 += (tri / 12.0) * (outer(a, a) + outer(b, b) + outer(c, c) + outer(sum, sum));
      // Core tetrahedron (apex, a, b, c): volume and moments.
      const double tet = (a - apex).dot((b - apex).cross(c - apex)) / 6.0;
      const Eigen::Vector3d tsum = apex + a + b + c;
      m.volume += tet;
      m.first += tet * tsum / 4.0;
      m.second += (tet / 20.0) * (outer(apex, apex) + outer(a, a) + outer(b, b) + outer(c, c) + outer(tsum, tsum));
    }
    // Slab: int_0^r int_F (x + t n)(x + t n)^T dA dt.
    const Eigen::Vector3d& n = face.normal;
    m.volume += area * r;
    m.first += r * m1 + 0.5 * r * r * area * n;
    m.second += r * m2 + 0.5 * r * r * (outer(m1, n) + outer(n, m1)) + (r * r * r / 3.0) * area * outer(n, n);
  }
  if (r == 0.0) return m;

  // Edge -> its two faces: the face whose loop runs a->b and the one running b->a.
  std::vector<std::array<int, 2>> edge_faces(shape.edges.size(), {-1, -1});
  auto edge_index = [&](int a, int b) {
    const std::array<int, 2> key{std::min(a, b), std::max(a, b)};
    const auto it = std::lower_bound(shape.edges.begin(), shape.edges.end(), key);
    return static_cast<std::size_t>(it - shape.edges.begin());
  };
  // Per vertex: solid angle (2 pi minus the face angles), U1, U2 accumulators.
  const std::size_t nv = shape.vertices.size();
  std::vector<double> omega(nv, 2.0 * kPi);
  for (std::size_t f = 0; f < nf; ++f) {
    const auto& loop = shape.faces[f].loop;
    const std::size_t n = loop.size();
    for (std::size_t i = 0; i < n; ++i) {
      const int prev = loop[(i + n - 1) % n];
      const int cur = loop[i];
      const int next = loop[(i + 1) % n];
      const Eigen::Vector3d u = shape.vertices[prev] - shape.vertices[cur];
      const Eigen::Vector3d w = shape.vertices[next] - shape.vertices[cur];
      omega[cur] -= std::atan2(u.cross(w).norm(), u.dot(w));
      const std::size_t e = edge_index(cur, next);
      edge_faces[e][cur < next ? 0 : 1] = static_cast<int>(f);
    }
  }
  std::vector<Eigen::Vector3d> u1(nv, Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix3d> u2(nv, Eigen::Matrix3d::Zero());
  for (std::size_t e = 0; e < shape.edges.size(); ++e) {
    const int ia = shape.edges[e][0];
    const int ib = shape.edges[e][1];
    const Eigen::Vector3d& p = shape.vertices[ia];
    const Eigen::Vector3d axis = shape.vertices[ib] - p;
    const double length = axis.norm();
    const Eigen::Vector3d dir = axis / length;
    const Eigen::Vector3d& n1 = shape.faces[edge_faces[e][0]].normal;
    const Eigen::Vector3d& n2 = shape.faces[edge_faces[e][1]].normal;
    const double phi = std::atan2(n1.cross(n2).norm(), n1.dot(n2));
    // Wedge x = p + z dir + s (cos psi a + sin psi b), psi in [0, phi], with
    // a = n1 and b the unit vector normal to dir towards n2.
    const Eigen::Vector3d a = n1;
    Eigen::Vector3d b = n2 - n2.dot(a) * a - n2.dot(dir) * dir;
    const double bn = b.norm();
    b = bn > 0.0 ? Eigen::Vector3d(b / bn) : Eigen::Vector3d(dir.cross(a));  // phi == 0: b unused
    const Eigen::Vector3d w1 = std::sin(phi) * a + (1.0 - std::cos(phi)) * b;
    const Eigen::Matrix3d w2 = (0.5 * phi + 0.25 * std::sin(2.0 * phi)) * outer(a, a) +
                               (0.5 * phi - 0.25 * std::sin(2.0 * phi)) * outer(b, b) +
                               (0.5 * std::sin(phi) * std::sin(phi)) * (outer(a, b) + outer(b, a));
    const Eigen::Vector3d c1 = length * p + 0.5 * length * length * dir;  // int_0^L c dz
    const Eigen::Matrix3d c2 = length * outer(p, p) + 0.5 * length * length * (outer(p, dir) + outer(dir, p)) +
                               (length * length * length / 3.0) * outer(dir, dir);  // int_0^L c c^T dz
    const double r2 = r * r;
    const double r3 = r2 * r;
    m.volume += 0.5 * r2 * phi * length;
    m.first += 0.5 * r2 * phi * c1 + (r3 / 3.0) * length * w1;
    m.second += 0.5 * r2 * phi * c2 + (r3 / 3.0) * (outer(c1, w1) + outer(w1, c1)) + 0.25 * r2 * r2 * length * w2;

    // Normal-cone fan sides for both end vertices: the side of edge e at
    // vertex v lies in the plane normal to the edge, spans the arc n1..n2 and
    // has outward (away from the cone) normal pointing from v along the edge.
    // Side area phi/2, first moment F = tan(phi/2)/3 (n1 + n2).
    const Eigen::Vector3d fan_first = (std::tan(0.5 * phi) / 3.0) * (n1 + n2);
    u1[ia] -= 0.5 * phi * dir;
    u1[ib] += 0.5 * phi * dir;
    u2[ia] -= outer(dir, fan_first);
    u2[ib] += outer(dir, fan_first);
  }
  for (std::size_t v = 0; v < nv; ++v) {
    // Divergence theorem over the unit cone K: int_cap u u^T = |K| I - sum out_k F_k^T.
    Eigen::Matrix3d cap2 = (omega[v] / 3.0) * Eigen::Matrix3d::Identity() + u2[v];
    cap2 = 0.5 * (cap2 + cap2.transpose());
    add_sector(m, shape.vertices[v], r, omega[v], u1[v], cap2);
  }
  return m;
}

}  // namespace

SolidMoments dilated_moments(const Shape& shape) {
  validate_shape(shape);
  return moments_of_valid_shape(shape);
}

MassProperties compute_mass_properties(const Shape& shape) {
  validate_shape(shape);
  // Moments about a point near the shape keep the parallel-axis step well
  // conditioned for shapes far from the origin.
  Shape local = shape;
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (const auto& v : shape.vertices) ref += v;
  ref /= static_cast<double>(shape.vertices.size());
  for (auto& v : local.vertices) v -= ref;
  for (auto& f : local.faces) f.offset -= f.normal.dot(ref);
  const SolidMoments m = moments_of_valid_shape(local);
  if (!(m.volume > 0.0)) throw std::invalid_argument("compute_mass_properties: shape has no volume");

  MassProperties p;
  p.volume = m.volume;
  const Eigen::Vector3d c = m.first / m.volume;
  p.centre = ref + c;
  const Eigen::Matrix3d cov = m.second - m.volume * outer(c, c);
  p.inertia = cov.trace() * Eigen::Matrix3d::Identity() - cov;
  p.inertia = 0.5 * (p.inertia + p.inertia.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(p.inertia);
  if (eig.info() != Eigen::Success) throw std::runtime_error("compute_mass_properties: eigen-solve failed");
  p.principal_moments = eig.eigenvalues();
  p.principal_axes = eig.eigenvectors();
  if (p.principal_axes.determinant() < 0.0) p.principal_axes.col(2) = -p.principal_axes.col(2);
  return p;
}

BodyFrameShape to_body_frame(const Shape& shape) {
  const MassProperties world = compute_mass_properties(shape);
  const Eigen::Matrix3d& axes = world.principal_axes;  // body -> world
  BodyFrameShape out;
  out.position = world.centre;
  out.orientation = Eigen::Quaterniond(axes).normalized();
  // q and -q are the same rotation: keep w >= 0 so equal shapes give equal
  // numbers.
  if (out.orientation.w() < 0.0) out.orientation.coeffs() = -out.orientation.coeffs();
  out.shape = shape;
  for (auto& v : out.shape.vertices) v = axes.transpose() * (v - world.centre);
  for (auto& f : out.shape.faces) {
    f.offset -= f.normal.dot(world.centre);
    f.normal = (axes.transpose() * f.normal).normalized();
  }
  out.mass.volume = world.volume;
  out.mass.centre = Eigen::Vector3d::Zero();
  out.mass.principal_moments = world.principal_moments;
  out.mass.inertia = world.principal_moments.asDiagonal();
  out.mass.principal_axes = Eigen::Matrix3d::Identity();
  return out;
}

}  // namespace talus::core
