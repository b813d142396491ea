#pragma once
// A trial object from an object of the set, resting on the table; its surface in its own frame (samplers,
// filters) and posed in the world as the host's triangle mesh (the simulated depth view). Not real-time
// code.

#include <Eigen/Core>
#include <vector>

#include "host/perception/point_cloud.hpp"
#include "sim/trials/grasp_trial.hpp"
#include "sim/trials/object_spec.hpp"

namespace gk::sim::trials {

// Where trial objects stand: in front of the arm, within reach of every approach the sources try.
inline constexpr double kTrialObjectX = 0.5, kTrialObjectY = 0.0;

// `spec` at rest on the table at (kTrialObjectX, kTrialObjectY), yaw 0 (rest_pose.hpp; throws ObjectError
// when it does not come to rest).
TrialObject trial_object(const ObjectSpec& spec);

// The object's surface (every part, as the plant builds it) in the object frame.
SurfaceMesh object_surface(const TrialObject& object);
// Its surface at object.config.pose as a host mesh.
host::TriangleMesh object_mesh_in_world(const TrialObject& object);

}  // namespace gk::sim::trials
