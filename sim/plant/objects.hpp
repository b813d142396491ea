#pragma once
// Built-in objects sized like the real household objects of the grasping experiments. Object frames
// have their origin at the centre of the footprint, z up, so pose.translation().z() = table top places
// the object on the table. docs/plant.md gives the sizes and masses.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "sim/plant/plant_config.hpp"

namespace gk::sim {

enum class BuiltinObject {
  kZwiebackBox,   // "zwieback_box": carton 175 x 55 x 105 mm standing on its long edge, 0.25 kg
  kSaltCylinder,  // "salt": cylinder d 55 mm, h 130 mm, 0.35 kg
  kSprayer,       // "sprayer": body box + neck cylinder + trigger head, 0.55 kg
  kMug,           // "mug": cylinder d 82 mm, h 95 mm with a handle, 0.35 kg
  kBall,          // "ball": sphere d 65 mm (tennis ball), 0.058 kg
  kReceiver,      // "receiver": telephone handset, handle box + two ellipsoid cups, 0.35 kg
  kDuck,          // "duck": rubber duck of ellipsoids on a flat base, 0.03 kg
};

// Names as used in scenario files, in enum order.
const std::vector<std::string_view>& builtin_object_names();
std::optional<BuiltinObject> builtin_object_from_name(std::string_view name);

// The object placed at `pose`. `name` defaults to the built-in's name.
ObjectConfig make_builtin_object(BuiltinObject kind,
                                 const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity(),
                                 std::string name = {});

// A single box (handy for tests and simple scenarios), origin at the bottom face centre.
ObjectConfig make_box_object(std::string name, const Eigen::Vector3d& size, double mass_kg,
                             const Eigen::Isometry3d& pose = Eigen::Isometry3d::Identity());

}  // namespace gk::sim
