#pragma once
// Wall contacts of a polyhedral grain (docs/polyhedral_step.md, "Walls"),
// evaluated inside the per-grain gather of step.hpp.
#include <kernels/contact_kinematics.hpp>
#include <kernels/contact_law.hpp>
#include <kernels/materials.hpp>
#include <kernels/polyhedral/mesh_wall_contacts.hpp>
#include <kernels/rigid_wall.hpp>
#include <kernels/wall_load.hpp>
#include <kernels/polyhedral/world_frame.hpp>
#include <kernels/shape_table.hpp>
#include <kernels/state.hpp>

namespace talus {

// Wall contacts of one polyhedral grain, evaluated inside the per-grain
// gather: one contact per core vertex within r of the wall, history per
// (grain, vertex, wall), in vertex order. Vertices suffice where the wall's
// distance is concave along the core: a plane (linear) and the inside of a
// cylinder (R - rho, rho convex), whose nearest points of a convex core are
// among its vertices. The outside of a cylinder is not (a face can rest on
// it between vertices): core::validate_scene refuses it for polyhedra.
template <class Physics>
struct PolyhedralWallContacts {
  int wall_count;
  DeviceView<RigidWall*> walls;
  DeviceView<PairLaw**> laws;          // [wall][material]
  DeviceView<Vec3**> history;          // [vertex slot][wall], friction only
  DeviceView<int**> touching_vertices;  // [grain][wall]: vertices touching at the last step, friction only
  ShapeTable shapes;
  WorldFrameCache cache;  // this step's world-frame vertices; cache.vertex_slot indexes the history too
  GrainState s;
  Vec3 gravity;
  WallLoadRecorder load;
  MeshWalls mesh;  // the mesh walls' triangles (none: triangle_count 0)
  MeshContactHistory mesh_history;

  // Called before the gather stores the new force: s.force(i) and s.torque(i)
  // are still the previous step's, used to predict the dashpot's velocity.
  KOKKOS_INLINE_FUNCTION void add(const int i, const Real history_dt, const Real prediction_dt, Vec3& force,
                                  Vec3& torque, ContactDissipation& lost) const {
    const GrainPose g = cached_pose(s, shapes, cache, i);
    const Vec3 vel = s.velocity(i), wb = s.angular_velocity(i);
    const Vec3 w = rotate(g.orientation, wb);
    const Real m = s.mass(i), r = shapes.sphero_radius(g.shape), reach = shapes.core_radius(g.shape) + r;
    const int mat = s.material_id(i);
    const int v0 = shapes.vertex_begin(g.shape), v1 = shapes.vertex_begin(g.shape + 1);
    for (int k = 0; k < wall_count; ++k) {
      const RigidWall wall = walls(k);
      const PairLaw law = laws(k, mat);
      if (wall_gap(wall, g.position, false).distance > reach) {
        // No vertex within r: forget what touched at the last step, if any.
        if constexpr (Physics::friction) {
          if (touching_vertices(i, k) > 0) {
            for (int v = 0; v < v1 - v0; ++v) {
              Vec3 h = history(cache.vertex_slot(i) + v, k);
              end_contact<Physics::friction, Physics::track_energy>(law, h, lost);
              history(cache.vertex_slot(i) + v, k) = h;
            }
            touching_vertices(i, k) = 0;
          }
        }
        if (load.record) load.store(i, k, {});
        continue;
      }
      int touching = 0;
      WallLoad on_wall;
      for (int v = v0; v < v1; ++v) {
        const Vec3 p = narrow::world_vertex(shapes, g, v);
        const WallGap gap = wall_gap(wall, p);
        const Real overlap = r - gap.distance;
        Vec3 h{0, 0, 0};
        if constexpr (Physics::friction) h = history(cache.vertex_slot(i) + (v - v0), k);
        if (overlap > 0) {
          // Contact point in the middle of the overlap, below the vertex.
          const Vec3 arm = (p - g.position) - (r - Real(0.5) * overlap) * gap.normal;
          Vec3 v_contact = point_velocity(vel, w, arm);
          Real vn_predicted = 0;
          if constexpr (Physics::damping)
            vn_predicted = dot(predicted_point_velocity(vel, wb, g.orientation, s.principal_inertia(i), m, s.force(i),
                                                        s.torque(i), gravity, arm, prediction_dt),
                               gap.normal);
          if (wall.moving) {
            const Vec3 v_wall = wall_velocity(wall, g.position + arm);
            v_contact -= v_wall;
            vn_predicted -= dot(v_wall, gap.normal);
          }
          const Vec3 f = contact_force<Physics::friction, Physics::damping, Physics::track_energy>(
              law, m, gap.normal, overlap, v_contact, vn_predicted, history_dt, h, lost);
          force += f;
          torque += cross(arm, f);
          ++touching;
          if (load.record) {
            on_wall.force -= f;
            on_wall.torque -= cross(g.position + arm - wall.point, f);
          }
        } else {
          end_contact<Physics::friction, Physics::track_energy>(law, h, lost);
        }
        if constexpr (Physics::friction) history(cache.vertex_slot(i) + (v - v0), k) = h;
      }
      if constexpr (Physics::friction) touching_vertices(i, k) = touching;
      (void)touching;
      if (load.record) load.store(i, k, on_wall);
    }
    // After the analytic walls, whose loop stored a mesh wall's load row empty.
    if (mesh.triangle_count > 0)
      add_polyhedral_mesh_contacts<Physics>(mesh, mesh_history, laws, load, shapes, s, g, i, gravity, history_dt,
                                            prediction_dt, force, torque, lost);
  }
};

}  // namespace talus
