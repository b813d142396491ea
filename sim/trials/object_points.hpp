#pragma once
// The surface of a trial object posed in the world: its vertices (for samplers and filters) and as the
// host's triangle mesh (for the simulated depth view). Not real-time code.

#include <Eigen/Core>
#include <vector>

#include "host/perception/point_cloud.hpp"
#include "sim/trials/grasp_trial.hpp"

namespace gk::sim::trials {

// The object's surface (every part, as the plant builds it) in the object frame.
SurfaceMesh object_surface(const TrialObject& object);
// Its vertices at object.config.pose.
std::vector<Eigen::Vector3d> object_points_in_world(const TrialObject& object);
// Its surface at object.config.pose as a host mesh.
host::TriangleMesh object_mesh_in_world(const TrialObject& object);

}  // namespace gk::sim::trials
