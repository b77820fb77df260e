#pragma once
// Device state of the grains as a structure of arrays: one view per quantity,
// indexed by grain. Every grain shape shares this layout; shape geometry lives
// elsewhere (by shape id) so that a sphere costs only these views.
#include <kernels/vec3.hpp>

#include <string>

namespace talus {

struct GrainState {
  int count = 0;
  DeviceView<Vec3*> position;          // centre of mass, world frame
  DeviceView<Quat*> orientation;       // unit quaternion, body frame -> world frame
  DeviceView<Vec3*> velocity;          // centre of mass, world frame
  DeviceView<Vec3*> angular_velocity;  // BODY frame (Euler's equations are integrated there)
  DeviceView<Vec3*> force;             // world frame, contacts only (gravity is applied by the integrator)
  DeviceView<Vec3*> torque;            // world frame, about the centre of mass
  DeviceView<Real*> mass;
  DeviceView<Vec3*> principal_inertia;  // diagonal of the inertia tensor in the body frame
  DeviceView<Real*> bounding_radius;    // for a sphere: its radius
  DeviceView<int*> shape_id;
  DeviceView<int*> material_id;

  GrainState() = default;
  explicit GrainState(int grain_count)
      : count(grain_count),
        position("position", grain_count),
        orientation("orientation", grain_count),
        velocity("velocity", grain_count),
        angular_velocity("angular_velocity", grain_count),
        force("force", grain_count),
        torque("torque", grain_count),
        mass("mass", grain_count),
        principal_inertia("principal_inertia", grain_count),
        bounding_radius("bounding_radius", grain_count),
        shape_id("shape_id", grain_count),
        material_id("material_id", grain_count) {}
};

}  // namespace talus
