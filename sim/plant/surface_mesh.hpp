#pragma once
// Closed triangle meshes: the surfaces of plant objects, for contact (sim/plant) and for point-cloud
// sampling and rendering (others). Plain data, metres, faces counter-clockwise seen from outside.
// Not real-time code: the generators allocate.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

namespace gk::sim {

struct SurfaceMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> faces;  // indices into vertices, CCW seen from outside

  // Appends `other` transformed by `pose` (other's frame expressed in this mesh's frame).
  void append(const SurfaceMesh& other, const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());
  bool empty() const { return faces.empty(); }
};

// Volume, centre of mass and inertia of a closed mesh of uniform density, from its signed tetrahedra.
struct MeshMassProperties {
  double volume = 0;                                       // m^3 (negative if the mesh is inside out)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();      // m
  Eigen::Matrix3d unit_inertia = Eigen::Matrix3d::Zero();  // m^2: inertia per unit mass about the centroid
};
MeshMassProperties compute_mass_properties(const SurfaceMesh& mesh);

// Returns an empty string if every edge is shared by exactly two faces in opposite directions and no
// face is degenerate; otherwise one line naming the first problem found.
std::string check_closed_mesh(const SurfaceMesh& mesh);

// Reverses every face (for meshes found to be inside out).
void flip_faces(SurfaceMesh& mesh);

// Splits every triangle into four (edge midpoints), repeatedly, until no edge is longer than max_edge or
// the next round would exceed max_faces. Keeps the surface closed. Elastic-foundation contact puts one
// spring per face, so a box-like user mesh with two triangles per side would stand on two points.
SurfaceMesh refine_mesh(const SurfaceMesh& mesh, double max_edge, std::size_t max_faces = 20000);

// Primitive surfaces centred on their frame origin. `max_edge` bounds the triangle size (m); contact by
// elastic foundation puts one spring per face, so surfaces that touch the table need small faces.
SurfaceMesh make_box_mesh(const Eigen::Vector3d& size, double max_edge = 1.0);          // full extents
SurfaceMesh make_cylinder_mesh(double radius, double length, double max_edge = 0.012);  // axis z
SurfaceMesh make_ellipsoid_mesh(const Eigen::Vector3d& semi_axes, int segments = 24);   // sphere if equal
// A circular tube (torus section) in the x-z plane around the y axis: centre-line radius `major`, tube
// radius `minor`, from angle -arc/2 to +arc/2 measured from +x, closed by flat end caps.
SurfaceMesh make_torus_arc_mesh(double major, double minor, double arc, int segments = 24, int sides = 12);

}  // namespace gk::sim
