#include "sim/trials/object_points.hpp"

#include "sim/plant/plant.hpp"
#include "sim/trials/rest_pose.hpp"

namespace gk::sim::trials {

TrialObject trial_object(const ObjectSpec& spec) {
  TrialObject o;
  o.id = spec.id;
  o.config = spec.config;
  o.config.name = spec.id;
  o.config.pose = rest_pose(spec, kTrialObjectX, kTrialObjectY, 0.0);
  o.size_m = spec.size_m;
  return o;
}

SurfaceMesh object_surface(const TrialObject& object) {
  // The plant builds every part's surface; a plant with the object alone is the one place that knows how.
  PlantConfig c;
  c.tool = ToolKind::kNone;
  c.objects = {object.config};
  c.objects.front().name = object.id.empty() ? std::string("object") : object.id;
  c.objects.front().pose = Eigen::Isometry3d::Identity();
  c.objects.front().pose.translation().z() = 1.0;  // clear of the table
  const Plant plant(c);
  return plant.object_surface(0);
}

host::TriangleMesh object_mesh_in_world(const TrialObject& object) {
  const SurfaceMesh s = object_surface(object);
  host::TriangleMesh m;
  m.vertices.resize(3, static_cast<Eigen::Index>(s.vertices.size()));
  for (std::size_t i = 0; i < s.vertices.size(); ++i)
    m.vertices.col(static_cast<Eigen::Index>(i)) = object.config.pose * s.vertices[i];
  m.triangles.resize(3, static_cast<Eigen::Index>(s.faces.size()));
  for (std::size_t i = 0; i < s.faces.size(); ++i)
    m.triangles.col(static_cast<Eigen::Index>(i)) =
        Eigen::Vector3i(s.faces[i][0], s.faces[i][1], s.faces[i][2]);
  return m;
}

}  // namespace gk::sim::trials
