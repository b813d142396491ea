#include "sim/trials/primitive_objects.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "hal/base/units.hpp"

namespace gk::sim {
namespace {

// SplitMix64: a portable sequence of uniform numbers in [0, 1); seed 0 gives 0.5 every time.
class Uniform {
 public:
  explicit Uniform(std::uint64_t seed) : state_(seed), nominal_(seed == 0) {}
  double next() {
    if (nominal_) return 0.5;
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return static_cast<double>(z >> 11) * 0x1.0p-53;
  }
  double in(double lo, double hi) { return lo + (hi - lo) * next(); }

 private:
  std::uint64_t state_;
  bool nominal_;
};

ShapeConfig box_at(const Eigen::Vector3d& size, const Eigen::Vector3d& centre, double yaw = 0.0) {
  ShapeConfig s;
  s.kind = ShapeKind::kBox;
  s.size = size;
  s.pose = Eigen::Isometry3d::Identity();
  s.pose.translation() = centre;
  s.pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return s;
}

ShapeConfig cylinder_at(double radius, double length, double z_centre) {
  ShapeConfig s;
  s.kind = ShapeKind::kCylinder;
  s.size = Eigen::Vector3d(radius, radius, length);
  s.pose = Eigen::Isometry3d::Identity();
  s.pose.translation() = Eigen::Vector3d(0, 0, z_centre);
  return s;
}

constexpr double kMinWallM = 0.004;
constexpr int kCupWallBoxes = 16;

}  // namespace

const char* to_string(PrimitiveKind kind) {
  switch (kind) {
    case PrimitiveKind::kBox:
      return "box";
    case PrimitiveKind::kCylinder:
      return "cylinder";
    case PrimitiveKind::kL:
      return "l";
    case PrimitiveKind::kU:
      return "u";
    case PrimitiveKind::kCup:
      return "cup";
  }
  return "?";
}

ObjectSpec make_primitive(PrimitiveKind kind, double aspect, double size_m, double concavity,
                          std::uint64_t seed, const ObjectDefaults& defaults) {
  aspect = std::clamp(aspect, 0.1, 10.0);
  concavity = std::clamp(concavity, 0.0, 0.9);
  Uniform u(seed);
  const bool round = kind == PrimitiveKind::kCylinder || kind == PrimitiveKind::kCup;
  // Outer width x, depth y, height z before scaling to size_m.
  const double width = u.in(0.85, 1.15);
  const double height = width * aspect * u.in(0.85, 1.15);
  const double depth = round ? width : width * u.in(0.55, 0.9);
  const double scale = size_m / std::max({width, height, depth});
  const double W = width * scale, H = height * scale, D = depth * scale;
  const double wall = std::max(kMinWallM, (1.0 - concavity) * 0.5 * std::min(W, H) * u.in(0.85, 1.15));

  ObjectSpec spec;
  spec.id = std::string(to_string(kind)) + "-" + std::to_string(seed);
  spec.source = "<primitive>";
  ObjectConfig& o = spec.config;
  switch (kind) {
    case PrimitiveKind::kBox:
      o.parts = {box_at({W, D, H}, {0, 0, H / 2})};
      break;
    case PrimitiveKind::kCylinder:
      o.parts = {cylinder_at(W / 2, H, H / 2)};
      break;
    case PrimitiveKind::kL: {
      // A base slab along x and an upright at -x.
      const double t = std::min(wall, 0.45 * H);
      const double up = std::min(wall, 0.45 * W);
      o.parts = {box_at({W, D, t}, {0, 0, t / 2}),
                 box_at({up, D, H - t}, {-W / 2 + up / 2, 0, t + (H - t) / 2})};
      break;
    }
    case PrimitiveKind::kU: {
      const double t = std::min(wall, 0.45 * H);
      const double up = std::min(wall, 0.3 * W);
      o.parts = {box_at({W, D, t}, {0, 0, t / 2}),
                 box_at({up, D, H - t}, {-W / 2 + up / 2, 0, t + (H - t) / 2}),
                 box_at({up, D, H - t}, {W / 2 - up / 2, 0, t + (H - t) / 2})};
      break;
    }
    case PrimitiveKind::kCup: {
      // A base disc and a ring of wall boxes (outer faces tangent to the rim) standing on the table.
      const double R = W / 2;
      const double w = std::min(wall, 0.45 * R);
      const double base = std::min(w, 0.3 * H);
      o.parts = {cylinder_at(R - w / 2, base, base / 2)};
      const double chord = 2.0 * R * std::tan(units::kPi / kCupWallBoxes);
      for (int k = 0; k < kCupWallBoxes; ++k) {
        const double a = 2.0 * units::kPi * k / kCupWallBoxes;
        const double r = R - w / 2;
        o.parts.push_back(box_at({w, chord, H}, {r * std::cos(a), r * std::sin(a), H / 2}, a));
      }
      break;
    }
  }
  o.name = spec.id;
  o.material.mu_static = o.material.mu_dynamic = defaults.friction;
  o.mass_kg = defaults.density_kg_m3 * object_volume(o);
  update_object_figures(spec);
  return spec;
}

}  // namespace gk::sim
