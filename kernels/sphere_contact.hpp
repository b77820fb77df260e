#pragma once
// The sphere family (docs/contact_model.md): sphere-sphere geometry and the
// contact evaluation over the candidate pairs, sphere-plane walls, and the
// family's contact model SphereContacts.
// Each pair writes its own record (force on the second grain, torques on both)
// into its slot; grains gather their records afterwards (step.hpp), so no
// floating-point atomics are needed and the sums are in a fixed order.
#include <kernels/contact_history.hpp>
#include <kernels/contact_kinematics.hpp>
#include <kernels/contact_law.hpp>
#include <kernels/state.hpp>

namespace talus {

// Geometry of two overlapping spheres. n from i to j; the contact point lies
// on the centre line at (ri^2 - rj^2 + d^2) / (2 d) from i's centre (the
// MechSys rule, docs/narrow_phase.md; the midpoint of the overlap for equal
// radii). Coincident centres (d = 0)
// take n = +z so the force stays finite.
struct SphereSphereGeometry {
  Vec3 normal;
  Vec3 point;
  Real overlap;
};

KOKKOS_INLINE_FUNCTION SphereSphereGeometry sphere_sphere_geometry(const Vec3& xi, const Vec3& xj, const Real ri,
                                                                    const Real rj) {
  const Vec3 d = xj - xi;
  const Real dist = norm(d);
  SphereSphereGeometry g;
  g.overlap = ri + rj - dist;
  g.normal = dist > Real(1e-12) * (ri + rj) ? d / dist : Vec3{0, 0, 1};
  const Real a = dist > 0 ? (ri * ri - rj * rj + dist * dist) / (2 * dist) : ri;
  g.point = xi + a * g.normal;
  return g;
}

// Evaluates every candidate pair: force records into `forces`, history updated
// in place, energy lost this step into `dissipation` (only with TrackEnergy;
// the view is empty otherwise). history_dt is the time over which the
// tangential displacement grows (the step; 0 when forces are only primed);
// prediction_dt the time over which velocities are extrapolated with the last
// accelerations for the dashpot (dt/2; 0 when primed from full-step
// velocities). For spheres the arm is along n, so rotation adds nothing to the
// normal velocity and the prediction needs the translational part only
// (gravity cancels in a pair).
template <bool Friction, bool Damping, bool TrackEnergy>
void evaluate_sphere_pairs(const GrainState& s, const PairList& list, const ContactHistory& history,
                           const MaterialTable& table, const DeviceView<PairForce*>& forces,
                           const DeviceView<ContactDissipation*>& dissipation, const Real history_dt,
                           const Real prediction_dt) {
  auto first = list.first;
  auto second = list.second;
  const PairShift shift = list.shift;
  auto position = s.position;
  auto orientation = s.orientation;
  auto velocity = s.velocity;
  auto angular_velocity = s.angular_velocity;
  auto radius = s.bounding_radius;
  auto mass = s.mass;
  auto force = s.force;
  auto material = s.material_id;
  auto laws = table.grain_grain;
  auto xi_view = history.tangential_displacement;
  Kokkos::parallel_for(
      "talus::sphere::pairs::evaluate", Kokkos::RangePolicy<ExecSpace>(0, list.pair_count), KOKKOS_LAMBDA(const int k) {
        // nvcc: a capture first used inside `if constexpr` is an error; name them here.
        (void)xi_view;
        (void)force;
        (void)dissipation;
        (void)prediction_dt;
        const int i = first(k), j = second(k);
        const Vec3 xi_pos = position(i), xj_pos = shifted(position(j), shift(k));  // j's image that i meets
        const SphereSphereGeometry g = sphere_sphere_geometry(xi_pos, xj_pos, radius(i), radius(j));
        const PairLaw law = laws(material(i), material(j));
        ContactDissipation lost{0, 0};
        PairForce rec{{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
        Vec3 xi{0, 0, 0};
        if constexpr (Friction) xi = xi_view(k);
        if (g.overlap > 0) {
          const Vec3 arm_i = g.point - xi_pos, arm_j = g.point - xj_pos;
          const Vec3 wi = rotate(orientation(i), angular_velocity(i));
          const Vec3 wj = rotate(orientation(j), angular_velocity(j));
          const Real mi = mass(i), mj = mass(j);
          const Vec3 vi = velocity(i), vj = velocity(j);
          const Vec3 v_rel = relative_contact_velocity(vi, wi, arm_i, vj, wj, arm_j);
          Real vn_predicted = 0;
          if constexpr (Damping)
            vn_predicted =
                dot(predicted_relative_centre_velocity(vi, force(i), mi, vj, force(j), mj, prediction_dt), g.normal);
          const Vec3 f = contact_force<Friction, Damping, TrackEnergy>(law, reduced_mass(mi, mj), g.normal, g.overlap,
                                                                       v_rel, vn_predicted, history_dt, xi, lost);
          rec.force_on_second = f;
          rec.torque_on_first = cross(arm_i, -f);
          rec.torque_on_second = cross(arm_j, f);
        } else {
          end_contact<Friction, TrackEnergy>(law, xi, lost);
        }
        forces(k) = rec;
        if constexpr (Friction) xi_view(k) = xi;
        if constexpr (TrackEnergy) dissipation(k) = lost;
      });
}

}  // namespace talus

#include <kernels/energy.hpp>
#include <kernels/engine_state.hpp>
#include <kernels/mesh_wall_contacts.hpp>
#include <kernels/rigid_wall.hpp>
#include <kernels/wall_load.hpp>

#include <utility>
#include <vector>

namespace talus {

// Wall contacts of one sphere, evaluated inside the per-grain gather (each
// grain owns its (grain, wall) history, so no other thread touches it).
template <class Physics>
struct SphereWallContacts {
  int wall_count;
  DeviceView<RigidWall*> walls;
  DeviceView<PairLaw**> laws;    // [wall][material]
  DeviceView<Vec3**> history;    // [grain][wall], empty without friction
  DeviceView<Vec3*> position;
  DeviceView<Quat*> orientation;
  DeviceView<Vec3*> velocity;
  DeviceView<Vec3*> angular_velocity;
  DeviceView<Real*> radius;
  DeviceView<Real*> mass;
  DeviceView<int*> material;
  DeviceView<Vec3*> last_force;
  Vec3 gravity;
  WallLoadRecorder load;
  MeshWalls mesh;  // the mesh walls' triangles (none: triangle_count 0)
  MeshContactHistory mesh_history;

  // Called before the gather stores the new force: last_force(i) is still the
  // previous step's, used to predict the dashpot's velocity (contact_law.hpp).
  KOKKOS_INLINE_FUNCTION void add(const int i, const Real history_dt, const Real prediction_dt, Vec3& force,
                                  Vec3& torque, ContactDissipation& lost) const {
    const Vec3 x = position(i);
    const Vec3 v = velocity(i);
    Vec3 v_predicted = v;
    if constexpr (Physics::damping) v_predicted = predicted_centre_velocity(v, last_force(i), mass(i), gravity, prediction_dt);
    const Vec3 w = rotate(orientation(i), angular_velocity(i));
    const Real r = radius(i), m = mass(i);
    const int mat = material(i);
    for (int k = 0; k < wall_count; ++k) {
      Vec3 h{0, 0, 0};
      if constexpr (Physics::friction) h = history(i, k);
      const RigidWall wall = walls(k);
      const Vec3 torque_before = torque;
      const Vec3 f = sphere_wall_force<Physics::friction, Physics::damping, Physics::track_energy>(
          wall, laws(k, mat), x, r, v, v_predicted, w, m, history_dt, h, torque, lost);
      force += f;
      if constexpr (Physics::friction) history(i, k) = h;
      // About the wall's point, the force acts at the contact point x + arm,
      // and cross(arm, f) is what the call added to the grain's torque.
      if (load.record) load.store(i, k, {-f, cross(x - wall.point, -f) - (torque - torque_before)});
    }
    // After the analytic walls, whose loop stored a mesh wall's load row empty.
    if (mesh.triangle_count > 0)
      add_sphere_mesh_contacts<Physics>(mesh, mesh_history, laws, load, i, mat, x, r, v, v_predicted, w, m,
                                        history_dt, force, torque, lost);
  }
};

// Spheres need nothing beyond the step's own arguments.
struct SphereSetup {};

// The sphere family's contact model: sphere-sphere pairs and sphere-plane
// walls, with their histories. A shape family provides the same members:
// on_rebuild, evaluate, wall_contacts, measure, forces, pair_lost.
template <class Physics>
class SphereContacts {
 public:
  DeviceView<PairForce*> forces;               // one record per candidate pair
  DeviceView<ContactDissipation*> pair_lost;   // this step, per pair (TrackEnergy only)

  SphereContacts(const GrainState& s, int pair_capacity, const std::vector<RigidWall>& walls, const SphereSetup&)
      : forces("pair_forces", pair_capacity), wall_count_(static_cast<int>(walls.size())) {
    if constexpr (Physics::friction) {
      history_[0] = ContactHistory(pair_capacity);
      history_[1] = ContactHistory(pair_capacity);
    }
    if constexpr (Physics::track_energy) pair_lost = DeviceView<ContactDissipation*>("pair_lost", pair_capacity);
    if constexpr (Physics::walls) {
      walls_ = upload_walls(walls);
      if constexpr (Physics::friction) wall_history_ = DeviceView<Vec3**>("wall_history", s.count, walls.size());
    }
  }

  ContactWork work() const { return {}; }  // no feature pairs

  // Room for pair_capacity candidate pairs in every per-pair buffer, the
  // history of the current list kept (kernels/step.hpp grows the lists).
  void grow_pairs(int pair_capacity) {
    Kokkos::resize(forces, pair_capacity);
    if constexpr (Physics::track_energy) Kokkos::resize(pair_lost, pair_capacity);
    if constexpr (Physics::friction) {
      history_[0].reserve_pairs(pair_capacity);
      history_[1].reserve_pairs(pair_capacity);
    }
  }

  // The pair list was rebuilt from `old_list` into `new_list`.
  HistoryStatus on_rebuild(const PairList& old_list, const PairList& new_list) {
    if constexpr (Physics::friction) {
      const HistoryStatus st = carry_history(old_list, history_[current_], new_list, history_[1 - current_]);
      if (st.ok) current_ = 1 - current_;
      return st;
    } else {
      const int cap = static_cast<int>(forces.extent(0));
      return {new_list.pair_count <= cap, new_list.pair_count, cap};
    }
  }

  void evaluate(const GrainState& s, const PairList& list, const MaterialTable& table, const Real history_dt,
                const Real prediction_dt) {
    evaluate_sphere_pairs<Physics::friction, Physics::damping, Physics::track_energy>(
        s, list, history_[current_], table, forces, pair_lost, history_dt, prediction_dt);
  }

  // Spheres' pairs read their images from the pair list: nothing to keep.
  void set_periodic(const DeviceView<Vec3*>&, const PeriodicBox&) {}

  // The walls' poses and velocities for the next evaluation (moving walls).
  void set_walls(const std::vector<RigidWall>& walls) {
    if constexpr (Physics::walls) copy_walls(walls, walls_);
    (void)walls;
  }

  SphereWallContacts<Physics> wall_contacts(const GrainState& s, const MaterialTable& table, const Vec3& gravity,
                                            const WallLoadRecorder& load) const {
    return {wall_count_, walls_, table.wall_grain, wall_history_, s.position, s.orientation, s.velocity,
            s.angular_velocity, s.bounding_radius, s.mass, s.material_id, s.force, gravity, load, mesh_,
            mesh_history_};
  }

  // The mesh walls (step.hpp builds them and owns their history).
  void set_meshes(const MeshWalls& mesh, const MeshContactHistory& history) {
    mesh_ = mesh;
    mesh_history_ = history;
  }

  // Elastic energy, contact counts and the largest overlap.
  void measure(const GrainState& s, const PairList& list, const MaterialTable& table, EnergyReport& r) const {
    auto first = list.first;
    auto second = list.second;
    const PairShift shift = list.shift;
    auto position = s.position;
    auto radius = s.bounding_radius;
    auto material = s.material_id;
    auto laws = table.grain_grain;
    auto xi_view = history_[current_].tangential_displacement;
    using Policy = Kokkos::RangePolicy<ExecSpace>;
    const int np = list.pair_count;
    Real elastic = 0, max_overlap = 0;
    int contacts = 0;
    Kokkos::parallel_reduce(
        "talus::sphere::measure::pair_elastic", Policy(0, np),
        KOKKOS_LAMBDA(const int k, Real& e) {
          (void)xi_view;  // nvcc: not first captured inside `if constexpr`
          const int i = first(k), j = second(k);
          const Real overlap = radius(i) + radius(j) - norm(shifted(position(j), shift(k)) - position(i));
          if (overlap > 0) {
            Vec3 xi{0, 0, 0};
            if constexpr (Physics::friction) xi = xi_view(k);
            e += contact_elastic_energy<Physics::friction>(laws(material(i), material(j)), overlap, xi);
          }
        },
        elastic);
    Kokkos::parallel_reduce(
        "talus::sphere::measure::pair_touching", Policy(0, np),
        KOKKOS_LAMBDA(const int k, int& c) {
          const int i = first(k), j = second(k);
          if (radius(i) + radius(j) - norm(shifted(position(j), shift(k)) - position(i)) > 0) ++c;
        },
        contacts);
    Kokkos::parallel_reduce(
        "talus::sphere::measure::pair_max_overlap", Policy(0, np),
        KOKKOS_LAMBDA(const int k, Real& m) {
          const int i = first(k), j = second(k);
          const Real overlap = radius(i) + radius(j) - norm(shifted(position(j), shift(k)) - position(i));
          if (overlap > m) m = overlap;
        },
        Kokkos::Max<Real>(max_overlap));
    r.elastic += elastic;
    r.pair_contacts += contacts;
    if (max_overlap > r.max_overlap) r.max_overlap = max_overlap;
    if constexpr (Physics::walls) {
      auto walls = walls_;
      auto wall_laws = table.wall_grain;
      auto wall_history = wall_history_;
      const int nw = wall_count_;
      Real wall_elastic = 0, wall_max = 0;
      int wall_contacts = 0;
      Kokkos::parallel_reduce(
          "talus::sphere::measure::wall_elastic", Policy(0, s.count),
          KOKKOS_LAMBDA(const int i, Real& e) {
            (void)wall_history;  // nvcc: not first captured inside `if constexpr`
            for (int k = 0; k < nw; ++k) {
              const Real overlap = sphere_wall_overlap(walls(k), position(i), radius(i));
              if (overlap > 0) {
                Vec3 xi{0, 0, 0};
                if constexpr (Physics::friction) xi = wall_history(i, k);
                e += contact_elastic_energy<Physics::friction>(wall_laws(k, material(i)), overlap, xi);
              }
            }
          },
          wall_elastic);
      Kokkos::parallel_reduce(
          "talus::sphere::measure::wall_touching", Policy(0, s.count),
          KOKKOS_LAMBDA(const int i, int& c) {
            for (int k = 0; k < nw; ++k)
              if (sphere_wall_overlap(walls(k), position(i), radius(i)) > 0) ++c;
          },
          wall_contacts);
      Kokkos::parallel_reduce(
          "talus::sphere::measure::wall_max_overlap", Policy(0, s.count),
          KOKKOS_LAMBDA(const int i, Real& m) {
            for (int k = 0; k < nw; ++k) {
              const Real overlap = sphere_wall_overlap(walls(k), position(i), radius(i));
              if (overlap > m) m = overlap;
            }
          },
          Kokkos::Max<Real>(wall_max));
      r.elastic += wall_elastic;
      r.wall_contacts += wall_contacts;
      if (wall_max > r.max_overlap) r.max_overlap = wall_max;
    }
  }

  // Checkpoints (engine_state.hpp): the tangential springs of the pairs of
  // `list` that carry one (any bit set), keyed by (i, j) in list order, and
  // the wall springs [grain][wall] whole.
  void export_history(const PairList& list, EngineState& out) const {
    if constexpr (Physics::friction) {
      const int n = list.pair_count;
      auto first = state_io::host_prefix(list.first, n);
      auto second = state_io::host_prefix(list.second, n);
      auto xi = state_io::host_prefix(history_[current_].tangential_displacement, n);
      std::vector<std::int64_t> keys;
      std::vector<double> values;
      for (int k = 0; k < n; ++k) {
        if (!state_io::any_bit(xi(k))) continue;
        keys.insert(keys.end(), {first(k), second(k)});
        state_io::put(values, xi(k));
      }
      out.integers["contacts.pair_key"] = keys;
      out.reals["contacts.pair_xi"] = values;
      if constexpr (Physics::walls) out.reals["contacts.wall_history"] = state_io::export_vec3_table(wall_history_);
    }
    (void)list;
    (void)out;
  }

  // The inverse, into the history of `list` (rebuilt from the imported
  // poses): a pair not in the state starts at zero; a key of the state that
  // is not among the pairs of `list` is an error (the lists differ).
  void import_history(const PairList& list, const EngineState& in) {
    if constexpr (Physics::friction) {
      const std::vector<std::int64_t>& keys = in.integer_block("contacts.pair_key");
      const std::vector<double>& values = in.real_block("contacts.pair_xi");
      const state_io::SortedKeys sorted(keys, 2, "contacts.pair_key");
      state_io::check_size(values, 3 * sorted.size(), "contacts.pair_xi");
      const int n = list.pair_count;
      auto first = state_io::host_prefix(list.first, n);
      auto second = state_io::host_prefix(list.second, n);
      auto view = history_[current_].tangential_displacement;
      auto xi = Kokkos::create_mirror_view(view);
      std::size_t found = 0;
      for (int k = 0; k < static_cast<int>(xi.extent(0)); ++k) xi(k) = Vec3{0, 0, 0};
      for (int k = 0; k < n; ++k) {
        const std::int64_t key[2] = {first(k), second(k)};
        const long at = sorted.find(key);
        if (at < 0) continue;
        xi(k) = state_io::vec3_at(values, static_cast<std::size_t>(at));
        ++found;
      }
      if (found != sorted.size())
        throw std::runtime_error("engine state: " + std::to_string(sorted.size() - found) + " of " +
                                 std::to_string(sorted.size()) +
                                 " springs of the state belong to no candidate pair rebuilt from its positions");
      Kokkos::deep_copy(view, xi);
      if constexpr (Physics::walls)
        state_io::import_vec3_table(wall_history_, in.real_block("contacts.wall_history"), "contacts.wall_history");
    }
    (void)list;
    (void)in;
  }

 private:
  int wall_count_ = 0;
  int current_ = 0;
  ContactHistory history_[2];
  DeviceView<RigidWall*> walls_;
  DeviceView<Vec3**> wall_history_;
  MeshWalls mesh_;
  MeshContactHistory mesh_history_;
};

struct SphereFamily {
  template <class Physics>
  using Contacts = SphereContacts<Physics>;
  using Setup = SphereSetup;
  static constexpr const char* name = "spheres";
};

}  // namespace talus
