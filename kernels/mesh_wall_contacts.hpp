#pragma once
// Contacts of grains with mesh walls (docs/mesh_walls.md), evaluated inside
// the per-grain gather of step.hpp after the analytic walls: the history of
// each (grain, contact key) in a per-grain table, the contact law applied to
// one contact, and the contacts of a sphere. The polyhedral grain's
// contacts are kernels/polyhedral/mesh_wall_contacts.hpp.
#include <kernels/contact_kinematics.hpp>
#include <kernels/contact_law.hpp>
#include <kernels/energy.hpp>
#include <kernels/materials.hpp>
#include <kernels/mesh_wall.hpp>
#include <kernels/state.hpp>
#include <kernels/wall_load.hpp>

#include <cstdint>
#include <string>

namespace talus {

// History slots of one grain: the contacts it has with mesh triangles at one
// step. A grain that needs more stops the run (MeshContactHistory::check).
inline constexpr int kMeshContactsPerGrain = 16;

// What a mesh contact joins: the grain's feature (a sphere's centre or a
// core vertex, edge or face) and the mesh's (a triangle, edge or vertex).
enum class MeshContactKind : std::uint64_t {
  PointFace = 0,    // grain point, triangle face
  PointEdge = 1,    // grain point, mesh edge
  PointVertex = 2,  // grain point, mesh vertex
  EdgeEdge = 3,     // grain edge, mesh edge
  FaceVertex = 4,   // grain face, mesh vertex
  EdgeVertex = 5,   // grain edge, mesh vertex
};

// A contact's key: kind, the grain's feature (local to its shape, 24 bits)
// and the mesh's (global, 36 bits). Stable across steps and resumes.
KOKKOS_INLINE_FUNCTION std::uint64_t mesh_contact_key(const MeshContactKind kind, const int grain_feature,
                                                      const int mesh_feature) {
  return (static_cast<std::uint64_t>(kind) << 60) | (static_cast<std::uint64_t>(grain_feature) << 36) |
         static_cast<std::uint64_t>(mesh_feature);
}

// The grains' mesh contacts. With friction, their tangential springs: row i
// holds count(i) contacts, each its key, spring and last contact point (for
// the hand-over); `needed` is the most contacts one grain had at one step
// where that was beyond the capacity (0: never). Always, what the energy
// report takes of them at the last step: per grain the elastic energy, the
// number of mesh walls it touches and the largest overlap.
struct MeshContactHistory {
  DeviceView<std::uint64_t**> key;
  DeviceView<Vec3**> xi;
  DeviceView<Vec3**> point;
  DeviceView<int*> count;
  DeviceView<int> needed;
  DeviceView<Real*> elastic;
  DeviceView<int*> touching;
  DeviceView<Real*> deepest;

  MeshContactHistory() = default;
  MeshContactHistory(const int grains, const bool friction)
      : elastic("mesh_contact_elastic", grains),
        touching("mesh_contact_touching", grains),
        deepest("mesh_contact_deepest", grains) {
    if (!friction) return;
    key = DeviceView<std::uint64_t**>("mesh_contact_key", grains, kMeshContactsPerGrain);
    xi = DeviceView<Vec3**>("mesh_contact_xi", grains, kMeshContactsPerGrain);
    point = DeviceView<Vec3**>("mesh_contact_point", grains, kMeshContactsPerGrain);
    count = DeviceView<int*>("mesh_contact_count", grains);
    needed = DeviceView<int>("mesh_contact_needed");
  }

  // The energy report's share of the mesh contacts (energy.hpp).
  void measure(EnergyReport& r) const {
    const int n = static_cast<int>(elastic.extent(0));
    auto e = elastic;
    auto c = touching;
    auto d = deepest;
    Real energy = 0, deep = 0;
    int contacts = 0;
    using Policy = Kokkos::RangePolicy<ExecSpace>;
    Kokkos::parallel_reduce(
        "talus::mesh::measure::elastic", Policy(0, n), KOKKOS_LAMBDA(const int i, Real& sum) { sum += e(i); }, energy);
    Kokkos::parallel_reduce(
        "talus::mesh::measure::touching", Policy(0, n), KOKKOS_LAMBDA(const int i, int& sum) { sum += c(i); },
        contacts);
    Kokkos::parallel_reduce(
        "talus::mesh::measure::max_overlap", Policy(0, n),
        KOKKOS_LAMBDA(const int i, Real& m) {
          if (d(i) > m) m = d(i);
        },
        Kokkos::Max<Real>(deep));
    r.elastic += energy;
    r.wall_contacts += contacts;
    if (deep > r.max_overlap) r.max_overlap = deep;
  }

  // Throws where a grain had more mesh contacts than its slots: their
  // springs were not all kept, so the run cannot go on as the law says.
  void check() const {
    if (!needed.data()) return;  // no friction: no table
    int most = 0;
    Kokkos::deep_copy(most, needed);
    if (most > 0)
      throw std::runtime_error("mesh wall contacts: a grain touched " + std::to_string(most) +
                               " mesh features at once, beyond the " + std::to_string(kMeshContactsPerGrain) +
                               " history slots a grain has (kernels/mesh_wall_contacts.hpp, kMeshContactsPerGrain): "
                               "coarsen the mesh where grains rest on it, or raise the constant");
  }
};

// Which mesh a contact key's mesh feature belongs to.
KOKKOS_INLINE_FUNCTION int mesh_of_key(const MeshWalls& m, const std::uint64_t key) {
  const auto kind = static_cast<MeshContactKind>(key >> 60);
  const int feature = static_cast<int>(key & ((std::uint64_t(1) << 36) - 1));
  if (kind == MeshContactKind::PointFace) return m.tri_mesh(feature);
  if (kind == MeshContactKind::PointEdge || kind == MeshContactKind::EdgeEdge) return m.mesh_of_edge(feature);
  return m.mesh_of_vertex(feature);
}

// One grain's mesh contacts at one step, in two passes: contact() collects
// them (in the order the grain's walk finds them), finish() gives each its
// spring and applies the contact law in that order. A contact's spring is
// the last step's of the same key; a contact that starts takes the spring of
// a contact of the same mesh that stopped at this step, the one whose last
// contact point is nearest (ties: the first in table order; each hands over
// once), as the narrow phase's hand-over (docs/polyhedral_step.md): a grain
// rolling from one triangle onto the next keeps its spring. Springs nobody
// takes are released. One thread per grain: no other thread reads or writes
// row i.
template <class Physics>
struct MeshContactStep {
  static constexpr int C = kMeshContactsPerGrain;
  const MeshWalls& mesh;
  const MeshContactHistory& history;
  const DeviceView<PairLaw**>& laws;  // [wall][material]
  const WallLoadRecorder& load;
  int grain;
  int material;
  Real mass;
  Real history_dt;
  int old_count = 0;
  int count = 0;
  std::uint64_t old_key[C];
  Vec3 old_xi[C];
  Vec3 old_point[C];
  bool kept[C];
  // This step's contacts, collected.
  std::uint64_t key[C];
  int mesh_index[C];
  Vec3 normal[C], arm[C], v_contact[C];
  Real overlap[C], vn_predicted[C];
  Vec3 centre{0, 0, 0};
  Real elastic = 0, deepest = 0;  // of the contacts applied, for the energy report

  KOKKOS_INLINE_FUNCTION MeshContactStep(const MeshWalls& m, const MeshContactHistory& h,
                                         const DeviceView<PairLaw**>& l, const WallLoadRecorder& rec, const int i,
                                         const int mat, const Real m_grain, const Real dt, const Vec3& x)
      : mesh(m), history(h), laws(l), load(rec), grain(i), material(mat), mass(m_grain), history_dt(dt), centre(x) {
    if constexpr (Physics::friction) {
      old_count = history.count(i);
      for (int k = 0; k < old_count; ++k) {
        old_key[k] = history.key(i, k);
        old_xi[k] = history.xi(i, k);
        old_point[k] = history.point(i, k);
        kept[k] = false;
      }
    }
  }

  // One contact with mesh mi, in the world frame: normal n from the mesh
  // towards the grain, overlap > 0, `a` from the grain's centre to the
  // contact point, v the grain's velocity there relative to the mesh's
  // material, vn its predicted normal part (contact_law.hpp). Beyond the
  // capacity the contact still pushes (without a spring) and the run stops
  // at the end of the advance (MeshContactHistory::check).
  KOKKOS_INLINE_FUNCTION void contact(const std::uint64_t k, const int mi, const Vec3& n, const Real o, const Vec3& a,
                                      const Vec3& v, const Real vn, Vec3& force, Vec3& torque,
                                      ContactDissipation& lost) {
    if (count < C) {
      key[count] = k;
      mesh_index[count] = mi;
      normal[count] = n;
      overlap[count] = o;
      arm[count] = a;
      v_contact[count] = v;
      vn_predicted[count] = vn;
    } else {
      Vec3 xi{0, 0, 0};
      apply(k, mi, n, o, a, v, vn, xi, force, torque, lost);
    }
    ++count;
  }

  KOKKOS_INLINE_FUNCTION void apply(const std::uint64_t k, const int mi, const Vec3& n, const Real o, const Vec3& a,
                                    const Vec3& v, const Real vn, Vec3& xi, Vec3& force, Vec3& torque,
                                    ContactDissipation& lost) {
    const int wall = mesh.mesh_wall(mi);
    const PairLaw law = laws(wall, material);
    const Vec3 f = contact_force<Physics::friction, Physics::damping, Physics::track_energy>(law, mass, n, o, v, vn,
                                                                                         history_dt, xi, lost);
    elastic += contact_elastic_energy<Physics::friction>(law, o, xi);
    if (o > deepest) deepest = o;
    force += f;
    torque += cross(a, f);
    if (load.record) {
      WallLoad on_wall = load.loads(grain, wall);
      on_wall.force -= f;
      const Vec3 about = mesh.moving && mesh.mesh_moves(mi) ? mesh.mesh_frame(mi).point_now() : mesh.mesh_point(mi);
      on_wall.torque -= cross(centre + a - about, f);
      load.loads(grain, wall) = on_wall;
    }
    (void)k;
  }

  // Contact c's point in its mesh's frame (where the stored points are).
  KOKKOS_INLINE_FUNCTION Vec3 in_frame(const int c) const {
    return frame_of_mesh(mesh, mesh_index[c]).to_mesh(centre + arm[c]);
  }

  KOKKOS_INLINE_FUNCTION void finish(Vec3& force, Vec3& torque, ContactDissipation& lost) {
    const int n = count < C ? count : C;
    Vec3 xi[C];
    bool found[C];
    for (int c = 0; c < n; ++c) {
      xi[c] = Vec3{0, 0, 0};
      found[c] = false;
    }
    if constexpr (Physics::friction) {
      for (int c = 0; c < n; ++c)
        for (int k = 0; k < old_count; ++k)
          if (!kept[k] && old_key[k] == key[c]) {
            xi[c] = old_xi[k];
            kept[k] = found[c] = true;
            break;
          }
      for (int c = 0; c < n; ++c) {
        if (found[c]) continue;
        const Vec3 p = in_frame(c);
        int best = -1;
        Real best_d2 = 0;
        for (int k = 0; k < old_count; ++k) {
          if (kept[k] || mesh_of_key(mesh, old_key[k]) != mesh_index[c]) continue;
          const Real d2 = norm2(old_point[k] - p);
          if (best < 0 || d2 < best_d2) {
            best = k;
            best_d2 = d2;
          }
        }
        if (best >= 0) {
          xi[c] = old_xi[best];
          kept[best] = true;
        }
      }
    }
    for (int c = 0; c < n; ++c) {
      apply(key[c], mesh_index[c], normal[c], overlap[c], arm[c], v_contact[c], vn_predicted[c], xi[c], force, torque,
            lost);
      if constexpr (Physics::friction) {
        history.key(grain, c) = key[c];
        history.xi(grain, c) = xi[c];
        history.point(grain, c) = in_frame(c);
      }
    }
    if constexpr (Physics::friction) {
      for (int k = 0; k < old_count; ++k)
        if (!kept[k]) {
          Vec3 spring = old_xi[k];
          end_contact<Physics::friction, Physics::track_energy>(
              laws(mesh.mesh_wall(mesh_of_key(mesh, old_key[k])), material), spring, lost);
        }
      history.count(grain) = n;
      if (count > C) Kokkos::atomic_fetch_max(&history.needed(), count);
    }
    // Touching (grain, wall) pairs, as the energy report counts walls.
    int walls = 0;
    for (int c = 0; c < n; ++c) {
      bool first = true;
      for (int b = 0; b < c && first; ++b) first = mesh_index[b] != mesh_index[c];
      if (first) ++walls;
    }
    history.elastic(grain) = elastic;
    history.touching(grain) = walls;
    history.deepest(grain) = deepest;
  }
};

// A sphere's mesh contacts: the closest point of each near triangle to the
// centre, under the exclusive rule of mesh_point_contact.
template <class Physics>
KOKKOS_INLINE_FUNCTION void add_sphere_mesh_contacts(const MeshWalls& mesh, const MeshContactHistory& history,
                                                     const DeviceView<PairLaw**>& laws, const WallLoadRecorder& load,
                                                     const int i, const int material, const Vec3& x, const Real r,
                                                     const Vec3& v, const Vec3& v_predicted, const Vec3& w,
                                                     const Real m, const Real history_dt, Vec3& force, Vec3& torque,
                                                     ContactDissipation& lost) {
  MeshContactStep<Physics> step(mesh, history, laws, load, i, material, m, history_dt, x);
  const Real reach = r + mesh.max_radius;
  const Vec3 box{reach, reach, reach};
  for_each_mesh_frame(mesh, [&](const int frame, const MeshFrame& fr) {
    const Vec3 xm = frame < 0 ? x : fr.to_mesh(x);  // the centre in the frame
    for_each_near_triangle(mesh, xm - box, xm + box, [&](const int t) {
      if (!in_mesh_frame(mesh, t, frame)) return;
      const MeshPointContact c = mesh_point_contact(mesh, t, xm);
      if (!c.owned) return;
      const int mi = mesh.tri_mesh(t);
      const Real rt = mesh.mesh_radius(mi);
      const Vec3 d = xm - c.closest;
      const Real dist = norm(d);
      const Real overlap = r + rt - dist;
      if (!(overlap > 0)) return;
      bool ok = true;
      const Vec3 normal_t = mesh.tri_normal(t);
      const Vec3 n = fr.to_world(unit_or_fallback(d, max_abs_coordinate(xm) + max_abs_coordinate(c.closest), normal_t, ok));
      const Vec3 arm = -(r - Real(0.5) * overlap) * n;
      const auto kind = c.kind == MeshFeature::Face   ? MeshContactKind::PointFace
                        : c.kind == MeshFeature::Edge ? MeshContactKind::PointEdge
                                                      : MeshContactKind::PointVertex;
      Vec3 v_rel = point_velocity(v, w, arm);
      Real vn = dot(v_predicted, n);
      if (frame >= 0) {
        const Vec3 vm = fr.velocity_at(x + arm);
        v_rel = v_rel - vm;
        vn = dot(v_predicted - vm, n);
      }
      step.contact(mesh_contact_key(kind, 0, c.id), mi, n, overlap, arm, v_rel, vn, force, torque, lost);
    });
  });
  step.finish(force, torque, lost);
}

}  // namespace talus
