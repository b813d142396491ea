#include "sim/plant/objects.hpp"

#include "hal/base/units.hpp"

namespace gk::sim {
namespace {

Eigen::Isometry3d at(double x, double y, double z) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

ShapeConfig box(const Eigen::Vector3d& size, const Eigen::Isometry3d& pose) {
  ShapeConfig s;
  s.kind = ShapeKind::kBox;
  s.size = size;
  s.pose = pose;
  return s;
}

ShapeConfig cylinder(double radius, double length, const Eigen::Isometry3d& pose) {
  ShapeConfig s;
  s.kind = ShapeKind::kCylinder;
  s.size = Eigen::Vector3d(radius, radius, length);
  s.pose = pose;
  return s;
}

ShapeConfig ellipsoid(const Eigen::Vector3d& semi_axes, const Eigen::Isometry3d& pose) {
  ShapeConfig s;
  s.kind = ShapeKind::kEllipsoid;
  s.size = semi_axes;
  s.pose = pose;
  return s;
}

ShapeConfig sphere(double radius, const Eigen::Isometry3d& pose) {
  ShapeConfig s;
  s.kind = ShapeKind::kSphere;
  s.size = Eigen::Vector3d::Constant(radius);
  s.pose = pose;
  return s;
}

}  // namespace

const std::vector<std::string_view>& builtin_object_names() {
  static const std::vector<std::string_view> names = {"zwieback_box", "salt",     "sprayer", "mug",
                                                      "ball",         "receiver", "duck"};
  return names;
}

std::optional<BuiltinObject> builtin_object_from_name(std::string_view name) {
  const auto& names = builtin_object_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<BuiltinObject>(i);
  return std::nullopt;
}

ObjectConfig make_builtin_object(BuiltinObject kind, const Eigen::Isometry3d& pose, std::string name) {
  ObjectConfig o;
  o.name =
      name.empty() ? std::string(builtin_object_names()[static_cast<std::size_t>(kind)]) : std::move(name);
  o.pose = pose;
  switch (kind) {
    case BuiltinObject::kZwiebackBox:
      // A 225 g rusk carton, standing on its long edge so the 55 mm side fits the 69 mm stroke.
      o.parts = {box(Eigen::Vector3d(0.175, 0.055, 0.105), at(0, 0, 0.0525))};
      o.mass_kg = 0.25;
      break;
    case BuiltinObject::kSaltCylinder:
      o.parts = {cylinder(0.0275, 0.13, at(0, 0, 0.065))};
      o.mass_kg = 0.35;
      break;
    case BuiltinObject::kSprayer:
      // 500 ml trigger sprayer: flat body, neck, trigger head with the trigger in front (+x).
      o.parts = {box(Eigen::Vector3d(0.095, 0.055, 0.16), at(0, 0, 0.08)),
                 cylinder(0.014, 0.03, at(0, 0, 0.175)),
                 box(Eigen::Vector3d(0.07, 0.035, 0.05), at(0.01, 0, 0.215)),
                 box(Eigen::Vector3d(0.012, 0.02, 0.035), at(0.035, 0, 0.175))};
      o.mass_kg = 0.55;
      break;
    case BuiltinObject::kMug: {
      ShapeConfig handle;
      handle.kind = ShapeKind::kMesh;
      handle.mesh = make_torus_arc_mesh(0.03, 0.007, units::deg_to_rad(240.0));
      handle.pose = at(0.053, 0, 0.05);
      o.parts = {cylinder(0.041, 0.095, at(0, 0, 0.0475)), handle};
      o.mass_kg = 0.35;
      break;
    }
    case BuiltinObject::kBall:
      o.parts = {sphere(0.0325, at(0, 0, 0.0325))};
      o.mass_kg = 0.058;
      break;
    case BuiltinObject::kReceiver:
      // Classic handset lying on the table: ear and mouth cups, a raised handle between them (+-x).
      o.parts = {box(Eigen::Vector3d(0.13, 0.04, 0.03), at(0, 0, 0.045)),
                 ellipsoid(Eigen::Vector3d(0.032, 0.03, 0.022), at(0.08, 0, 0.022)),
                 ellipsoid(Eigen::Vector3d(0.032, 0.03, 0.022), at(-0.08, 0, 0.022))};
      o.mass_kg = 0.35;
      break;
    case BuiltinObject::kDuck:
      // The belly is flattened (a thin base plate) so the duck stands, as the real toy does.
      o.parts = {box(Eigen::Vector3d(0.05, 0.035, 0.006), at(0, 0, 0.003)),
                 ellipsoid(Eigen::Vector3d(0.045, 0.032, 0.028), at(0, 0, 0.03)),
                 sphere(0.02, at(0.022, 0, 0.068)),
                 ellipsoid(Eigen::Vector3d(0.014, 0.009, 0.005), at(0.045, 0, 0.066))};
      o.mass_kg = 0.03;
      o.material.corner_stiffness_n_per_m = 1e4;  // soft rubber
      o.material.hertz_modulus_pa = 2e6;
      break;
  }
  return o;
}

ObjectConfig make_box_object(std::string name, const Eigen::Vector3d& size, double mass_kg,
                             const Eigen::Isometry3d& pose) {
  ObjectConfig o;
  o.name = std::move(name);
  o.parts = {box(size, at(0, 0, size.z() / 2))};
  o.mass_kg = mass_kg;
  o.pose = pose;
  return o;
}

}  // namespace gk::sim
