#pragma once
// Small value types for device code: 3-vectors and unit quaternions.
// Plain aggregates (no constructors beyond aggregate init) so they live in
// views and registers alike and compile for every Kokkos backend.
#include <kernels/compat.hpp>
#include <kernels/config.hpp>

namespace talus {

struct Vec3 {
  Real x, y, z;
};

KOKKOS_INLINE_FUNCTION Vec3 operator+(const Vec3& a, const Vec3& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
KOKKOS_INLINE_FUNCTION Vec3 operator-(const Vec3& a, const Vec3& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
KOKKOS_INLINE_FUNCTION Vec3 operator-(const Vec3& a) { return {-a.x, -a.y, -a.z}; }
KOKKOS_INLINE_FUNCTION Vec3 operator*(Real s, const Vec3& a) { return {s * a.x, s * a.y, s * a.z}; }
KOKKOS_INLINE_FUNCTION Vec3 operator*(const Vec3& a, Real s) { return {s * a.x, s * a.y, s * a.z}; }
KOKKOS_INLINE_FUNCTION Vec3 operator/(const Vec3& a, Real s) { return {a.x / s, a.y / s, a.z / s}; }
KOKKOS_INLINE_FUNCTION Vec3& operator+=(Vec3& a, const Vec3& b) {
  a.x += b.x;
  a.y += b.y;
  a.z += b.z;
  return a;
}
KOKKOS_INLINE_FUNCTION Vec3& operator-=(Vec3& a, const Vec3& b) {
  a.x -= b.x;
  a.y -= b.y;
  a.z -= b.z;
  return a;
}
KOKKOS_INLINE_FUNCTION Real dot(const Vec3& a, const Vec3& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
KOKKOS_INLINE_FUNCTION Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
KOKKOS_INLINE_FUNCTION Real norm2(const Vec3& a) { return dot(a, a); }
KOKKOS_INLINE_FUNCTION Real norm(const Vec3& a) { return compat::sqrt(dot(a, a)); }

// Unit quaternion q = w + (x, y, z) rotating body-frame vectors into the world frame.
struct Quat {
  Real w, x, y, z;
};

KOKKOS_INLINE_FUNCTION Quat operator*(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z, a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x, a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
KOKKOS_INLINE_FUNCTION Quat conjugate(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }
KOKKOS_INLINE_FUNCTION Quat normalized(const Quat& q) {
  const Real s = Real(1) / compat::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
  return {q.w * s, q.x * s, q.y * s, q.z * s};
}

// v' = q v q*, written out (two cross products) to avoid building the matrix.
KOKKOS_INLINE_FUNCTION Vec3 rotate(const Quat& q, const Vec3& v) {
  const Vec3 u{q.x, q.y, q.z};
  const Vec3 t = Real(2) * cross(u, v);
  return v + q.w * t + cross(u, t);
}
// Inverse rotation: world frame into body frame.
KOKKOS_INLINE_FUNCTION Vec3 rotate_inverse(const Quat& q, const Vec3& v) { return rotate(conjugate(q), v); }

}  // namespace talus
