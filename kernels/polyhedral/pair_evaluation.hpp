#pragma once
// The per-grain-pair evaluation (docs/polyhedral_step.md, "Evaluation" and
// "Hand-over"): after the geometry pass, one thread per candidate grain pair
// hands history over from stopping to starting feature pairs, applies the
// shared contact law to every touching feature pair with its own xi, ends
// the contacts that touched at the last step, and sums forces and torques,
// in list order, into the grain pair's PairForce record.
//
// Hand-over: when, at one step, feature pairs of a grain pair start touching
// while others stop, each starting pair (in list order) takes the xi of the
// stopping pair whose last contact point is nearest to its new one (ties:
// first in list order); each stopping pair hands over once. A stopping pair
// that no starting pair takes forgets its history.
//
// Springs (feature_pair_history.hpp): a grain pair keeps a record for each
// entry that touched at the last step. A hand-over passes the stopping
// entry's record to the starting one; an ending contact frees its record; a
// contact starting afresh takes a free one. A grain pair whose entries that
// touched at the last step or touch now outnumber its records is left as it
// was and deferred: the evaluation reports the records it needs, the caller
// makes room and evaluates the deferred grain pairs alone (the same
// arithmetic, so the run is the run that had room).
#include <kernels/contact_kinematics.hpp>
#include <kernels/contact_law.hpp>
#include <kernels/materials.hpp>
#include <kernels/polyhedral/clearance.hpp>
#include <kernels/polyhedral/feature_pair_list.hpp>
#include <kernels/polyhedral/world_frame.hpp>
#include <kernels/polyhedral_contact.hpp>
#include <kernels/state.hpp>

#include <cstdint>

namespace talus::polyhedral {

// The per-grain-pair evaluation, one thread per candidate grain pair: the
// hand-over, the contact law and the sums, in list order, of the grain pair's
// force record, over the entries of `Entries`.
template <class Physics, class Entries>
struct PairEvaluation {
  static constexpr bool friction = Physics::friction;
  static constexpr bool damping = Physics::damping;
  static constexpr bool energy = Physics::track_energy;

  ShapeTable t;
  GrainState s;
  DeviceView<int*> first, second;
  PairShift shift;  // of the second grain's image (periodic axes)
  DeviceView<PairLaw**> laws;
  FeaturePairList fp;
  DeviceView<std::uint8_t*> touches;               // this step's overlap > 0, per listed feature pair
  DeviceView<PolyhedralContactGeometry*> geometry;  // this step's, where it touches
  DeviceView<PairForce*> forces;
  DeviceView<ContactDissipation*> lost_view;
  Real history_dt, prediction_dt;
  DeviceView<Real*> path;  // P_i
  bool skip;
  Entries entries;
  DeviceView<std::uint8_t*> deferred;  // per grain pair: left for want of records
  bool deferred_only = false;          // evaluate the deferred grain pairs alone

  // Hands over history among the entries of grain pair k at this step (the
  // header).
  KOKKOS_INLINE_FUNCTION void hand_over(const int k) const {
    const int begin = entries.begin(k), end = entries.end(k);
    for (int a = begin; a < end; ++a) {
      const int m = entries.entry(a);
      if (!touches(m) || fp.touching(m)) continue;  // not starting
      const Vec3 p = geometry(m).point;
      int best = -1;
      Real best_d2 = 0;
      for (int b = begin; b < end; ++b) {
        const int o = entries.entry(b);
        if (!fp.touching(o) || touches(o)) continue;  // not stopping (or already handed over)
        const Real d2 = norm2(fp.springs.last_point(k, fp.springs.find(k, fp.id(o))) - p);
        if (best < 0 || d2 < best_d2) {
          best = o;
          best_d2 = d2;
        }
      }
      if (best < 0) return;  // every stopping pair has handed over
      fp.springs.id(k, fp.springs.find(k, fp.id(best))) = fp.id(m);  // the spring moves; its point is renewed below
      fp.touching(best) = 0;
    }
  }

  KOKKOS_INLINE_FUNCTION void operator()(const int k, int& most_needed) const {
    if (deferred_only) {
      if (!deferred(k)) return;
      deferred(k) = 0;
    }
    const int i = first(k), j = second(k);
    if (skip && path(i) + path(j) < fp.pair_clearance(k)) {
      // Every feature pair is apart and none touched at the last step (the
      // pair clearance, set_pair_clearance): no force, nothing ends.
      forces(k) = PairForce{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
      if constexpr (energy) lost_view(k) = ContactDissipation{0, 0};
      return;
    }
    const GrainPose gi = grain_pose(s, i), gj = grain_pose(s, j, shift(k));
    const int begin = entries.begin(k), end = entries.end(k);
    const PairLaw law = laws(s.material_id(i), s.material_id(j));
    const Real mi = s.mass(i), mj = s.mass(j);
    const Real m_red = reduced_mass(mi, mj);
    const Vec3 vi = s.velocity(i), vj = s.velocity(j);
    const Vec3 wbi = s.angular_velocity(i), wbj = s.angular_velocity(j);
    const Vec3 wi = rotate(gi.orientation, wbi), wj = rotate(gj.orientation, wbj);
    ContactDissipation lost{0, 0};
    PairForce rec{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};

    if constexpr (friction) {
      // The geometry pass ran first, so that starting contacts can inherit
      // the history of stopping ones before any force is computed. The
      // records needed: entries that touched at the last step or touch now
      // (those that touched are all on the exact list).
      bool starting = false, stopping = false;
      int needed = 0;
      for (int a = begin; a < end; ++a) {
        const int m = entries.entry(a);
        const bool now = touches(m), before = fp.touching(m);
        if (now && !before) starting = true;
        if (!now && before) stopping = true;
        needed += (now || before) ? 1 : 0;
      }
      if (needed > fp.springs.records) {
        deferred(k) = 1;
        if (needed > most_needed) most_needed = needed;
        return;
      }
      if (starting && stopping) hand_over(k);
    }

    for (int a = begin; a < end; ++a) {
      const int m = entries.entry(a);
      if (!touches(m)) {
        // Not touching: only a contact that touched at the last step ends.
        if constexpr (friction) {
          if (fp.touching(m)) {
            const int r = fp.springs.find(k, fp.id(m));
            Vec3 xi = fp.springs.xi(k, r);
            end_contact<friction, energy>(law, xi, lost);
            fp.springs.id(k, r) = kFreeRecord;
            fp.touching(m) = 0;
          }
        }
        continue;
      }
      const PolyhedralContactGeometry c = geometry(m);
      Vec3 xi{0, 0, 0};
      int r = -1;
      if constexpr (friction) {
        r = fp.springs.find(k, fp.id(m));
        if (r < 0) r = fp.springs.take(k, fp.id(m));  // a contact starting afresh
        xi = fp.springs.xi(k, r);
      }
      const Vec3 arm_i = c.point - gi.position, arm_j = c.point - gj.position;
      const Vec3 v_rel = relative_contact_velocity(vi, wi, arm_i, vj, wj, arm_j);
      Real vn_predicted = 0;
      if constexpr (damping) {
        // Gravity acts on both grains alike and cancels in the relative velocity.
        const Vec3 zero{0, 0, 0};
        const Vec3 vpi = predicted_point_velocity(vi, wbi, gi.orientation, s.principal_inertia(i), mi, s.force(i),
                                                  s.torque(i), zero, arm_i, prediction_dt);
        const Vec3 vpj = predicted_point_velocity(vj, wbj, gj.orientation, s.principal_inertia(j), mj, s.force(j),
                                                  s.torque(j), zero, arm_j, prediction_dt);
        vn_predicted = dot(vpj - vpi, c.normal);
      }
      const Vec3 f = contact_force<friction, damping, energy>(law, m_red, c.normal, c.overlap, v_rel, vn_predicted,
                                                              history_dt, xi, lost);
      rec.force_on_second += f;
      rec.torque_on_first += cross(arm_i, -f);
      rec.torque_on_second += cross(arm_j, f);
      if constexpr (friction) {
        fp.touching(m) = 1;
        fp.springs.last_point(k, r) = c.point;
        fp.springs.xi(k, r) = xi;
      }
    }
    forces(k) = rec;
    if constexpr (energy) lost_view(k) = lost;
    // The pair clearance for the next step (the geometry pass renewed the
    // entries' clearances, this pass the touching flags).
    fp.pair_clearance(k) = grain_pair_clearance(fp, entries, k, friction);
  }
};

}  // namespace talus::polyhedral
