#pragma once
// Prescribed wall motion (docs/contact_model.md, "Walls"): a schedule of
// segments in time order; during [start, stop) a segment moves the wall
// rigidly at a constant velocity and angular velocity about a pivot that
// travels with it; between segments and after the last the wall is still.
// Positions are piecewise linear in time (rotations piecewise uniform). The
// pose at t is computed from the schedule in closed form, never summed step
// by step, so a run resumed at step n sees the walls of the uninterrupted run.
#include <kernels/integrate.hpp>
#include <kernels/rigid_wall.hpp>

#include <vector>

namespace talus {

struct WallMotionSegment {
  Real start = 0;  // s
  Real stop = 0;   // s, > start
  Vec3 velocity{0, 0, 0};          // m/s
  Vec3 angular_velocity{0, 0, 0};  // rad/s
  Vec3 pivot{0, 0, 0};             // where the rotation axis passes at `start`
};

using WallMotion = std::vector<WallMotionSegment>;

// `initial` (its pose at t = 0, still) moved by `motion` up to time t, with
// the velocity of the segment running at t.
inline RigidWall wall_at(const RigidWall& initial, const WallMotion& motion, const Real t) {
  RigidWall w = initial;
  w.moving = false;
  w.velocity = w.angular_velocity = Vec3{0, 0, 0};
  for (const WallMotionSegment& seg : motion) {
    if (t < seg.start) break;
    const Real tau = (t < seg.stop ? t : seg.stop) - seg.start;
    const Quat q = advance_orientation(Quat{1, 0, 0, 0}, seg.angular_velocity, tau);  // omega tau about omega
    const Vec3 shift = tau * seg.velocity;
    w.point = seg.pivot + rotate(q, w.point - seg.pivot) + shift;
    w.normal = rotate(q, w.normal);
    w.turn = q * w.turn;
    if (t < seg.stop) {
      w.moving = true;
      w.velocity = seg.velocity;
      w.angular_velocity = seg.angular_velocity;
      w.pivot = seg.pivot + shift;
    }
  }
  return w;
}

inline std::vector<RigidWall> walls_at(const std::vector<RigidWall>& initial, const std::vector<WallMotion>& motions,
                                       const Real t) {
  std::vector<RigidWall> out = initial;
  for (std::size_t k = 0; k < motions.size() && k < out.size(); ++k) out[k] = wall_at(initial[k], motions[k], t);
  return out;
}

inline bool any_motion(const std::vector<WallMotion>& motions) {
  for (const WallMotion& m : motions)
    if (!m.empty()) return true;
  return false;
}

}  // namespace talus
