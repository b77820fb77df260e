#pragma once
// Mesh wall contacts of a polyhedral grain (docs/mesh_walls.md), inside the
// per-grain gather. Each near triangle is a flat core of sphero-radius r_t;
// the feature pairs are those of the narrow phase (docs/narrow_phase.md)
// with the triangle as the second core:
//  * grain vertex – triangle face, mesh edge or mesh vertex: the closest
//    point of the triangle to the vertex under mesh_point_contact's rule
//    (one contact per mesh feature however many triangles share it); a
//    vertex near a mesh edge defers to an edge of its own that crosses that
//    edge (the crossing rule, crossing_owns), and one near a mesh vertex to
//    a face of its own that takes the mesh vertex;
//  * grain edge – mesh edge: the crossing rule, with the normal in the
//    mesh edge's region; taken by the edge's lowest triangle;
//  * grain face – mesh vertex: the vertex in the face's prism, the normal
//    in the vertex's region; taken by the vertex's lowest triangle;
//  * grain edge – mesh vertex: the vertex in the edge's region (the narrow
//    phase's V–E rule with the mesh vertex as the vertex: it projects
//    inside the edge, outside both of the edge's faces, and no mesh edge at
//    it crosses the grain's edge), the normal in the vertex's region; taken
//    by the vertex's lowest triangle. A grain vertex near a mesh vertex
//    defers to an edge of its own that takes it (V–V defers to E–V).
// Flat features (a coplanar diagonal, a vertex inside a flat patch) take no
// edge-edge, face-vertex or edge-vertex contact: the faces around them
// carry it.
#include <kernels/contact_kinematics.hpp>
#include <kernels/feature_distance.hpp>
#include <kernels/feature_pairs.hpp>
#include <kernels/mesh_wall_contacts.hpp>
#include <kernels/polyhedral/world_frame.hpp>
#include <kernels/shape_table.hpp>
#include <kernels/state.hpp>

namespace talus {

template <class Physics>
KOKKOS_INLINE_FUNCTION void add_polyhedral_mesh_contacts(const MeshWalls& mesh, const MeshContactHistory& history,
                                                         const DeviceView<PairLaw**>& laws,
                                                         const WallLoadRecorder& load, const ShapeTable& shapes,
                                                         const GrainState& s, const GrainPose& g, const int i,
                                                         const Vec3& gravity, const Real history_dt,
                                                         const Real prediction_dt, Vec3& force, Vec3& torque,
                                                         ContactDissipation& lost) {
  const Vec3 vel = s.velocity(i), wb = s.angular_velocity(i);
  const Vec3 w = rotate(g.orientation, wb);
  const Real m = s.mass(i), r = shapes.sphero_radius(g.shape), core = shapes.core_radius(g.shape);
  const int v0 = shapes.vertex_begin(g.shape), v1 = shapes.vertex_begin(g.shape + 1);
  const int e0 = shapes.edge_begin(g.shape), e1 = shapes.edge_begin(g.shape + 1);
  const int f0 = shapes.face_begin(g.shape), f1 = shapes.face_begin(g.shape + 1);
  MeshContactStep<Physics> step(mesh, history, laws, load, i, s.material_id(i), m, history_dt, g.position);
  const Real reach = core + r + mesh.max_radius;
  const Vec3 box{reach, reach, reach};
  for_each_mesh_frame(mesh, [&](const int frame, const MeshFrame& fr) {
    // The grain in the frame (MeshFrame::to_mesh): a translated frame moves
    // its cached vertices too; a turned one turns the grain, whose vertices
    // are then computed from its shape.
    GrainPose gf = g;
    if (frame >= 0) {
      gf.position = fr.to_mesh(g.position);
      if (fr.turns) {
        gf.orientation = fr.orientation_in_mesh(g.orientation);
        gf.world_vertices = nullptr;
        gf.world_normals = nullptr;
      } else {
        gf.image = shifted(g.image, -fr.shift);
      }
    }
    const GrainPose& gm = gf;
    const Vec3 centre = gm.position;
    // One contact: p_grain on the core, n from the mesh to the grain (in
    // the frame); the contact law takes them in the world.
    const auto touch = [&](const std::uint64_t key, const int mi, const Vec3& p_grain, const Vec3& n_in_frame,
                           const Real overlap) {
      const Vec3 n = fr.to_world(n_in_frame);
      const Vec3 arm = fr.to_world((p_grain - centre) - (r - Real(0.5) * overlap) * n_in_frame);
      const Vec3 vm = frame < 0 ? Vec3{0, 0, 0} : fr.velocity_at(g.position + arm);
      Real vn_predicted = 0;
      if constexpr (Physics::damping) {
        const Vec3 vp = predicted_point_velocity(vel, wb, g.orientation, s.principal_inertia(i), m, s.force(i),
                                                 s.torque(i), gravity, arm, prediction_dt);
        vn_predicted = frame < 0 ? dot(vp, n) : dot(vp - vm, n);
      }
      (void)prediction_dt;
      const Vec3 v_rel = frame < 0 ? point_velocity(vel, w, arm) : point_velocity(vel, w, arm) - vm;
      step.contact(key, mi, n, overlap, arm, v_rel, vn_predicted, force, torque, lost);
    };
    // Whether grain edge ge owns a contact with mesh vertex q (at Q): the
    // V–E rule (narrow::vertex_edge) with the mesh vertex as the vertex and
    // the mesh's edges at q as its edges, and the normal (into n, from Q to
    // the edge's closest point, into p) in the vertex's region.
    const auto edge_owns_vertex = [&](const int ge, const int q, const Vec3& Q, Vec3& p, Vec3& n) {
      const Vec3 q0 = narrow::world_vertex(shapes, gm, shapes.edge_vertex(ge, 0));
      const Vec3 q1 = narrow::world_vertex(shapes, gm, shapes.edge_vertex(ge, 1));
      if (narrow::projects_past(Q, q0, q1) || narrow::projects_past(Q, q1, q0)) return false;
      for (int k = 0; k < 2; ++k) {
        const int f = shapes.edge_face(ge, k);
        if (f >= 0 && !(narrow::face_side(shapes, gm, f, shapes.edge_face_slot(ge, k), Q) < 0)) return false;
      }
      for (int k = mesh.vertex_tri_begin(q); k < mesh.vertex_tri_begin(q + 1); ++k) {
        const int u = mesh.vertex_tris(k), s = vertex_slot(mesh, u, q);
        if (narrow::crossing_owns(Q, mesh.corner(u, s + 1 < 3 ? s + 1 : 0), q0, q1) ||
            narrow::crossing_owns(mesh.corner(u, s > 0 ? s - 1 : 2), Q, q0, q1))
          return false;
      }
      Real s;
      bool ok = true;
      p = point_segment_distance(Q, q0, q1, centre - Q, s).p_j;
      n = unit_or_fallback(p - Q, max_abs_coordinate(Q) + max_abs_coordinate(p), centre - Q, ok);
      return ok && in_vertex_region(mesh, q, n);
    };
    // Whether x lies inside the grain's core (behind every face plane).
    const auto core_holds = [&](const Vec3& x) {
      for (int f = f0; f < f1; ++f)
        if (dot(x - narrow::WorldLoopVertex{shapes, gm, shapes.face_loop_begin(f)}(0),
                narrow::world_face_normal(shapes, gm, f)) >= 0)
          return false;
      return true;
    };
    for_each_near_triangle(mesh, centre - box, centre + box, [&](const int t) {
      if (!in_mesh_frame(mesh, t, frame)) return;
      const int mi = mesh.tri_mesh(t);
      const Real rt = mesh.mesh_radius(mi), touching = r + rt;
      if (norm(centre - closest_triangle_feature(mesh, t, centre).closest) > core + touching) return;
      const Vec3 nt = mesh.tri_normal(t);
      // Grain vertices against the triangle's closest feature.
      for (int v = v0; v < v1; ++v) {
        const Vec3 p = narrow::world_vertex(shapes, gm, v);
        const MeshPointContact c = mesh_point_contact(mesh, t, p);
        if (!c.owned) continue;
        const Vec3 d = p - c.closest;
        const Real overlap = touching - norm(d);
        if (!(overlap > 0)) continue;
        bool deferred = false;
        if (c.kind == MeshFeature::Edge) {
          const int slot = edge_slot(mesh, t, c.id);
          const Vec3 a = mesh.corner(t, slot), b = mesh.corner(t, slot + 1 < 3 ? slot + 1 : 0);
          for (int k = shapes.vertex_edge_begin(v); k < shapes.vertex_edge_begin(v + 1) && !deferred; ++k) {
            const Vec3 other = narrow::world_vertex(shapes, gm, narrow::other_vertex(shapes, shapes.vertex_edges(k), v));
            deferred = narrow::crossing_owns(p, other, a, b);
          }
        } else if (c.kind == MeshFeature::Vertex && mesh.vertex_active(c.id)) {
          for (int k = shapes.vertex_face_begin(v); k < shapes.vertex_face_begin(v + 1) && !deferred; ++k) {
            const int f = shapes.vertex_faces(k), begin = shapes.face_loop_begin(f);
            const Vec3 nf = narrow::world_face_normal(shapes, gm, f);
            const PointPolygonDistance pp = point_polygon_distance(
                c.closest, nf, shapes.face_loop_begin(f + 1) - begin, narrow::WorldLoopVertex{shapes, gm, begin});
            deferred = pp.inside && pp.height > Real(-0.5) * shapes.face_depth(f) && in_vertex_region(mesh, c.id, -nf);
          }
          for (int k = shapes.vertex_edge_begin(v); k < shapes.vertex_edge_begin(v + 1) && !deferred; ++k) {
            Vec3 pe, ne;
            deferred = edge_owns_vertex(shapes.vertex_edges(k), c.id, c.closest, pe, ne);
          }
        }
        if (deferred) continue;
        bool ok = true;
        const Vec3 side = dot(centre - c.closest, nt) < 0 ? -nt : nt;
        const Vec3 n = unit_or_fallback(d, max_abs_coordinate(p) + max_abs_coordinate(c.closest), side, ok);
        const auto kind = c.kind == MeshFeature::Face   ? MeshContactKind::PointFace
                          : c.kind == MeshFeature::Edge ? MeshContactKind::PointEdge
                                                        : MeshContactKind::PointVertex;
        touch(mesh_contact_key(kind, v - v0, c.id), mi, p, n, overlap);
      }
      // Grain edges against the mesh edges this triangle takes.
      for (int slot = 0; slot < 3; ++slot) {
        const int e = mesh.tri_edge(t, slot);
        if (mesh.edge_owner(e) != t || !mesh.edge_active(e)) continue;
        const Vec3 a = mesh.corner(t, slot), b = mesh.corner(t, slot + 1 < 3 ? slot + 1 : 0);
        for (int ge = e0; ge < e1; ++ge) {
          const Vec3 q0 = narrow::world_vertex(shapes, gm, shapes.edge_vertex(ge, 0));
          const Vec3 q1 = narrow::world_vertex(shapes, gm, shapes.edge_vertex(ge, 1));
          if (!narrow::crossing_owns(a, b, q0, q1)) continue;
          const SegmentSegmentDistance sd = segment_segment_distance(a, b, q0, q1, centre - a);
          Vec3 n = cross(b - a, q1 - q0);
          n = n / norm(n);  // not parallel: crossing_owns
          // A mesh is a sheet: the grain's edge may pass its edge on the
          // side away from the grain's centre (a grain below a tube's rim,
          // its edge above the rim inside the tube) without touching it. So
          // n points to the grain's edge, and towards the centre only where
          // the mesh edge's point lies inside the core (the sheet cuts the
          // grain: a deep contact, pushed out on the centre's side).
          const bool cuts = core_holds(sd.p_i);
          if (cuts ? dot(n, centre - sd.p_i) < 0 : dot(n, sd.p_j - sd.p_i) < 0) n = -n;
          const Real overlap = touching - dot(sd.p_j - sd.p_i, n);
          if (!(overlap > 0) || !in_edge_region(mesh, e, n)) continue;
          touch(mesh_contact_key(MeshContactKind::EdgeEdge, ge - e0, e), mi, sd.p_j, n, overlap);
        }
      }
      // Mesh vertices this triangle takes against the grain's faces ...
      for (int slot = 0; slot < 3; ++slot) {
        const int q = mesh.tri_vertex(t, slot);
        if (mesh.vertex_owner(q) != t || !mesh.vertex_active(q)) continue;
        const Vec3 Q = mesh.vertex(q);
        if (norm(Q - centre) > core + touching) continue;  // beyond the core's reach
        for (int f = f0; f < f1; ++f) {
          const Vec3 nf = narrow::world_face_normal(shapes, gm, f);
          const int begin = shapes.face_loop_begin(f);
          const PointPolygonDistance pp = point_polygon_distance(Q, nf, shapes.face_loop_begin(f + 1) - begin,
                                                                 narrow::WorldLoopVertex{shapes, gm, begin});
          if (!pp.inside || !(pp.height > Real(-0.5) * shapes.face_depth(f))) continue;
          const Real overlap = touching - pp.height;
          if (!(overlap > 0) || !in_vertex_region(mesh, q, -nf)) continue;
          touch(mesh_contact_key(MeshContactKind::FaceVertex, f - f0, q), mi, Q - pp.height * nf, -nf, overlap);
        }
        // ... and against the grain's edges.
        for (int ge = e0; ge < e1; ++ge) {
          Vec3 p, n;
          if (!edge_owns_vertex(ge, q, Q, p, n)) continue;
          const Real overlap = touching - norm(p - Q);
          if (!(overlap > 0)) continue;
          touch(mesh_contact_key(MeshContactKind::EdgeVertex, ge - e0, q), mi, p, n, overlap);
        }
      }
    });
  });
  step.finish(force, torque, lost);
}

}  // namespace talus
