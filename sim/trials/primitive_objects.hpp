#pragma once
// Procedural objects for diverse grasp trials: boxes and cylinders of varied aspect, and concave objects
// made of boxes (an L, a U) or of a cylinder base with a wall of boxes around it (a cup). Deterministic for a
// seed on every platform (the seed drives a SplitMix64 sequence, not a std:: distribution).
// Not real-time code.

#include <array>
#include <cstdint>

#include "sim/trials/object_spec.hpp"

namespace gk::sim {

enum class PrimitiveKind : std::uint8_t { kBox, kCylinder, kL, kU, kCup };
inline constexpr std::array<PrimitiveKind, 5> kPrimitiveKinds = {
    PrimitiveKind::kBox, PrimitiveKind::kCylinder, PrimitiveKind::kL, PrimitiveKind::kU, PrimitiveKind::kCup};
const char* to_string(PrimitiveKind kind);  // "box", "cylinder", "l", "u", "cup"

// An object whose outer height is about `aspect` x its width (0.1..10) and whose longest side is `size_m`.
// `concavity` (0..0.9) thins the walls of the concave kinds: 0 leaves walls half the outer size thick,
// 0.9 a tenth of that (never below 4 mm); boxes and cylinders ignore it. The seed varies the proportions
// by up to +-15 % and a box's depth between 0.55 and 0.9 of its width; seed 0 gives the nominal
// proportions (no variation, a box 0.725 deep). Mass = defaults.density_kg_m3 x the
// parts' volume, friction = defaults.friction; id "<kind>-<seed>", source "<primitive>".
ObjectSpec make_primitive(PrimitiveKind kind, double aspect, double size_m, double concavity,
                          std::uint64_t seed, const ObjectDefaults& defaults = {});

}  // namespace gk::sim
