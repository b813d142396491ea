#include "sim/lockstep/scenario.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hal/base/units.hpp"
#include "hal/platform/data_dir.hpp"
#include "sim/plant/allegro_data.hpp"
#include "sim/plant/mesh_file.hpp"
#include "sim/plant/objects.hpp"
#include "sim/plant/ur5_data.hpp"

namespace gk::sim {
namespace fs = std::filesystem;
constexpr double kTablePenetrationM = 0.002;
using json = nlohmann::json;
namespace inproc = hal::inproc;

// ---------------------------------------------------------------------------------------------------
// Fault specs

namespace {

bool parse_uint(std::string_view s, std::uint32_t& out) {
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    s.remove_prefix(2);
    base = 16;
  }
  if (s.empty()) return false;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out, base);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

struct KindInfo {
  const char* name;
  const char* alias;
  FaultEvent::Kind kind;
  inproc::FaultKind fault;
  enum class Param : std::uint8_t { kNone, kProbability, kDuration, kDelay, kIdentifier } param;
};
constexpr KindInfo kKinds[] = {
    {"drop", "drop", FaultEvent::Kind::kBus, inproc::FaultKind::kDrop, KindInfo::Param::kProbability},
    {"burst", "burst-loss", FaultEvent::Kind::kBus, inproc::FaultKind::kBurstLoss,
     KindInfo::Param::kDuration},
    {"delay", "delay", FaultEvent::Kind::kBus, inproc::FaultKind::kDelay, KindInfo::Param::kDelay},
    {"duplicate", "dup", FaultEvent::Kind::kBus, inproc::FaultKind::kDuplicate,
     KindInfo::Param::kProbability},
    {"corrupt", "corrupt", FaultEvent::Kind::kBus, inproc::FaultKind::kCorrupt,
     KindInfo::Param::kProbability},
    {"errors", "error-frames", FaultEvent::Kind::kBus, inproc::FaultKind::kErrorFrames,
     KindInfo::Param::kProbability},
    {"busoff", "bus-off", FaultEvent::Kind::kBus, inproc::FaultKind::kBusOff, KindInfo::Param::kDuration},
    {"babble", "babble", FaultEvent::Kind::kBus, inproc::FaultKind::kBabble, KindInfo::Param::kIdentifier},
    {"silent", "silent", FaultEvent::Kind::kBus, inproc::FaultKind::kSilent, KindInfo::Param::kDuration},
    {"estop", "e-stop", FaultEvent::Kind::kEmergencyStop, inproc::FaultKind::kDrop,
     KindInfo::Param::kDuration},
    {"reboot", "power-cycle", FaultEvent::Kind::kReboot, inproc::FaultKind::kDrop, KindInfo::Param::kNone},
};

}  // namespace

bool parse_fault(std::string_view text, FaultEvent& out, std::string& error) {
  return parse_fault(text, FaultUnits::kSeconds, out, error);
}

bool parse_fault(std::string_view text, FaultUnits units, FaultEvent& out, std::string& error) {
  const auto fail = [&](const std::string& why) {
    error = fault_error(text, why);
    return false;
  };
  const FaultSpecParts parts = split_fault_spec(text);
  if (!parts.has_time) return fail("expected KIND[:TARGET]@TIME[:PARAM]");
  const std::string_view kind_name = parts.kind;
  const std::string_view target = parts.target;
  const KindInfo* info = nullptr;
  for (const KindInfo& k : kKinds) {
    if (kind_name == k.name || kind_name == k.alias) info = &k;
  }
  if (info == nullptr) {
    return fail("unknown kind '" + std::string(kind_name) +
                "' (drop, burst, delay, duplicate, corrupt, errors, busoff, babble, silent, estop, reboot)");
  }
  FaultEvent ev;
  ev.text = std::string(text);
  ev.kind = info->kind;
  if (info->kind == FaultEvent::Kind::kBus || info->kind == FaultEvent::Kind::kReboot) {
    if (!parts.has_target || target.empty()) return fail("needs a target: KIND:BUS[.NODE]@TIME");
    const std::size_t dot = target.find('.');
    ev.bus = std::string(target.substr(0, dot));
    if (dot != std::string_view::npos) {
      ev.target = std::string(target.substr(dot + 1));
      if (ev.target.empty()) return fail("empty node after '.'");
    }
    if (ev.bus.empty()) return fail("empty bus name");
    if (info->fault == inproc::FaultKind::kSilent && ev.target.empty()) {
      return fail("silent needs a node: silent:BUS.NODE@TIME");
    }
  } else if (!target.empty()) {
    return fail("estop takes no target");
  }
  // Time: START[-STOP], then an optional :PARAM (in kSecondsOrSuffix, "5ms" and "2s" are seconds too).
  if (parts.has_param && parts.param.empty()) return fail("empty parameter after ':'");
  const std::string param_text = units == FaultUnits::kSecondsOrSuffix && parts.has_param
                                     ? fault_param_seconds(parts.param)
                                     : parts.param;
  const std::string_view param = param_text;
  double start = 0.0, stop = -1.0;
  switch (parse_fault_times(parts.times, start, stop)) {
    case FaultTimesError::kNone:
      break;
    case FaultTimesError::kBadStart:
      return fail("bad start time (seconds >= 0)");
    case FaultTimesError::kStartBeyond:
      return fail("start time beyond " + std::string(kMaxFaultTimeText) + " s");
    case FaultTimesError::kBadStop:
      return fail("bad stop time (seconds > start)");
    case FaultTimesError::kStopBeyond:
      return fail("stop time beyond " + std::string(kMaxFaultTimeText) + " s");
  }
  if (info->kind == FaultEvent::Kind::kReboot && stop >= 0.0) {
    return fail("a reboot is one instant: reboot:BUS[.NODE]@TIME");
  }
  ev.start_ns = from_seconds(start);
  ev.stop_ns = stop >= 0.0 ? from_seconds(stop) : inproc::kForever;
  inproc::FaultSpec& spec = ev.spec;
  spec.kind = info->fault;
  double value = 0.0;
  std::uint32_t id = 0;
  switch (info->param) {
    case KindInfo::Param::kNone:
      if (!param.empty()) return fail("takes no parameter");
      break;
    case KindInfo::Param::kProbability:
      if (!param.empty() && (!parse_fault_number(param, value) || value < 0.0 || value > 1.0)) {
        return fail("parameter must be a probability in [0, 1]");
      }
      spec.probability = param.empty() ? 1.0 : value;
      break;
    case KindInfo::Param::kDuration:
      if (!param.empty()) {
        if (!parse_fault_number(param, value) || value <= 0.0)
          return fail("parameter must be a duration in seconds > 0");
        if (value > kMaxFaultTimeS) return fail("duration beyond " + std::string(kMaxFaultTimeText) + " s");
        if (stop >= 0.0) return fail("give either START-STOP or a duration, not both");
        ev.stop_ns = ev.start_ns + from_seconds(value);
      } else if (info->fault == inproc::FaultKind::kBurstLoss && stop < 0.0) {
        return fail("burst needs a duration (PARAM) or START-STOP");
      }
      break;
    case KindInfo::Param::kDelay:
      if (param.empty() || !parse_fault_number(param, value) || value <= 0.0 || value > 10.0) {
        return fail("delay needs a delay in seconds (0 < d <= 10)");
      }
      spec.delay_ns = from_seconds(value);
      break;
    case KindInfo::Param::kIdentifier: {
      // As in candump: 8 hex digits name a 29-bit identifier, anything shorter an 11-bit one.
      const bool extended = param.size() == 10 && (param.substr(0, 2) == "0x" || param.substr(0, 2) == "0X");
      if (!param.empty() && !parse_uint(param, id)) return fail("parameter must be a CAN identifier");
      if (extended && id > 0x1FFFFFFF) return fail("a 29-bit identifier must be <= 0x1FFFFFFF");
      if (!extended && id > 0x7FF) {
        return fail(
            "an 11-bit identifier must be <= 0x7FF (write a 29-bit one with 8 hex digits, e.g. 0x00000800)");
      }
      spec.babble_id = id;
      spec.babble_extended = extended;
      break;
    }
  }
  spec.start_ns = ev.start_ns;
  spec.stop_ns = ev.stop_ns;
  out = std::move(ev);
  return true;
}

const std::vector<std::string>& simulator_bus_names() {
  static const std::vector<std::string> names = {"arm", "hand", "tool", "host"};
  return names;
}

// ---------------------------------------------------------------------------------------------------
// JSON reading with field paths

namespace {

class Reader {
 public:
  Reader(const json& j, std::string path, const std::string& source)
      : j_(j), path_(std::move(path)), source_(source) {}

  [[noreturn]] void fail(const std::string& why) const {
    throw ScenarioError(source_ + ": " + (path_.empty() ? std::string("(top level)") : path_) + ": " + why);
  }
  const std::string& path() const { return path_; }
  const json& raw() const { return j_; }

  void expect_object(std::initializer_list<const char*> allowed) const {
    if (!j_.is_object()) fail("expected an object");
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      bool known = false;
      for (const char* a : allowed) known = known || it.key() == a;
      if (!known) Reader(it.value(), child_path(it.key()), source_).fail("unknown field");
    }
  }
  bool has(const char* key) const { return j_.is_object() && j_.contains(key); }
  Reader at(const char* key) const { return Reader(j_.at(key), child_path(key), source_); }
  Reader at(std::size_t i) const { return Reader(j_.at(i), path_ + "[" + std::to_string(i) + "]", source_); }
  std::size_t size() const { return j_.size(); }

  double number() const {
    if (!j_.is_number()) fail("expected a number");
    const double v = j_.get<double>();
    if (!std::isfinite(v)) fail("expected a finite number");
    return v;
  }
  double number(double lo, double hi) const {
    const double v = number();
    if (v < lo || v > hi) {
      std::ostringstream o;
      o << "must be in [" << lo << ", " << hi << "]";
      fail(o.str());
    }
    return v;
  }
  std::uint64_t uint(std::uint64_t hi) const {
    if (!j_.is_number_integer() ||
        (j_.is_number_integer() && !j_.is_number_unsigned() && j_.get<std::int64_t>() < 0)) {
      fail("expected a non-negative integer");
    }
    const std::uint64_t v = j_.get<std::uint64_t>();
    if (v > hi) fail("must be <= " + std::to_string(hi));
    return v;
  }
  bool boolean() const {
    if (!j_.is_boolean()) fail("expected true or false");
    return j_.get<bool>();
  }
  std::string string() const {
    if (!j_.is_string()) fail("expected a string");
    return j_.get<std::string>();
  }
  template <std::size_t N>
  std::array<double, N> numbers() const {
    if (!j_.is_array() || j_.size() != N) fail("expected an array of " + std::to_string(N) + " numbers");
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = at(i).number();
    return out;
  }

  // Optional fields.
  void opt(const char* key, double& v) const {
    if (has(key)) v = at(key).number();
  }
  void opt(const char* key, double& v, double lo, double hi) const {
    if (has(key)) v = at(key).number(lo, hi);
  }
  void opt(const char* key, bool& v) const {
    if (has(key)) v = at(key).boolean();
  }
  template <typename T>
  void opt_uint(const char* key, T& v, std::uint64_t hi) const {
    if (has(key)) v = static_cast<T>(at(key).uint(hi));
  }

 private:
  std::string child_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const json& j_;
  std::string path_;
  const std::string& source_;
};

Eigen::Isometry3d read_pose(const Reader& r) {
  r.expect_object({"xyz", "rpy"});
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  if (r.has("xyz")) {
    const auto p = r.at("xyz").numbers<3>();
    for (std::size_t i = 0; i < 3; ++i) {
      if (std::fabs(p[i]) > 100.0) r.at("xyz").at(i).fail("must be in [-100, 100] m");
    }
    pose.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  if (r.has("rpy")) {
    const auto a = r.at("rpy").numbers<3>();
    pose.linear() = (Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
  }
  return pose;
}

// Friction coefficients are > 0 (a zero coefficient makes every grasp slip).
void check_friction(const Reader& r, const ContactMaterialConfig& m) {
  for (const char* key : {"mu_static", "mu_dynamic"}) {
    const double v = std::string_view(key) == "mu_static" ? m.mu_static : m.mu_dynamic;
    if (!(v > 0.0)) {
      if (r.has(key)) r.at(key).fail("must be > 0");
      r.fail(std::string(key) + " must be > 0");
    }
  }
}

void read_friction(const Reader& r, ContactMaterialConfig& m) {
  if (r.raw().is_number()) {
    m.mu_static = m.mu_dynamic = r.number(0.0, 10.0);
    if (!(m.mu_static > 0.0)) r.fail("must be > 0");
    return;
  }
  r.expect_object({"mu_static", "mu_dynamic", "mu_viscous"});
  r.opt("mu_static", m.mu_static, 0.0, 10.0);
  r.opt("mu_dynamic", m.mu_dynamic, 0.0, 10.0);
  r.opt("mu_viscous", m.mu_viscous, 0.0, 100.0);
  if (m.mu_static < m.mu_dynamic) r.fail("mu_static must be >= mu_dynamic");
  if (r.has("mu_static") || r.has("mu_dynamic")) check_friction(r, m);
}

void read_material(const Reader& r, ContactMaterialConfig& m) {
  r.expect_object({"hertz_modulus_pa", "foundation_pa_per_m", "corner_stiffness_n_per_m",
                   "dissipation_s_per_m", "mu_static", "mu_dynamic", "mu_viscous"});
  r.opt("hertz_modulus_pa", m.hertz_modulus_pa, 1.0, 1e13);
  r.opt("foundation_pa_per_m", m.foundation_pa_per_m, 1.0, 1e15);
  r.opt("corner_stiffness_n_per_m", m.corner_stiffness_n_per_m, 1.0, 1e10);
  r.opt("dissipation_s_per_m", m.dissipation_s_per_m, 0.0, 100.0);
  r.opt("mu_static", m.mu_static, 0.0, 10.0);
  r.opt("mu_dynamic", m.mu_dynamic, 0.0, 10.0);
  r.opt("mu_viscous", m.mu_viscous, 0.0, 100.0);
  if (m.mu_static < m.mu_dynamic) r.fail("mu_static must be >= mu_dynamic");
  if (r.has("mu_static") || r.has("mu_dynamic")) check_friction(r, m);
}

// The shape keys of an object entry (exactly one of box, sphere, cylinder, ellipsoid, mesh; mesh_scale);
// the caller checks the entry's other keys.
ObjectShape read_shape(const Reader& r, const std::string& base_dir) {
  int n_shapes = 0;
  for (const char* key : {"box", "sphere", "cylinder", "ellipsoid", "mesh"}) n_shapes += r.has(key) ? 1 : 0;
  if (n_shapes != 1) r.fail("give exactly one of box, sphere, cylinder, ellipsoid, mesh");
  if (r.has("mesh_scale") && !r.has("mesh")) r.at("mesh_scale").fail("only for a mesh");
  ObjectShape out;
  ShapeConfig& shape = out.shape;
  if (r.has("box")) {
    const auto s = r.at("box").numbers<3>();
    if (s[0] <= 0 || s[1] <= 0 || s[2] <= 0) r.at("box").fail("box extents must be > 0");
    shape.kind = ShapeKind::kBox;
    shape.size = Eigen::Vector3d(s[0], s[1], s[2]);
    shape.pose.translation() = Eigen::Vector3d(0, 0, s[2] / 2);  // origin at the bottom face centre
    out.volume_m3 = s[0] * s[1] * s[2];
  } else if (r.has("sphere")) {
    const double radius = r.at("sphere").number(1e-4, 10.0);
    shape.kind = ShapeKind::kSphere;
    shape.size = Eigen::Vector3d(radius, radius, radius);
    shape.pose.translation() = Eigen::Vector3d(0, 0, radius);
    out.volume_m3 = 4.0 / 3.0 * units::kPi * radius * radius * radius;
  } else if (r.has("cylinder")) {
    const Reader c = r.at("cylinder");
    c.expect_object({"radius", "length"});
    if (!c.has("radius") || !c.has("length")) c.fail("needs radius and length");
    const double radius = c.at("radius").number(1e-4, 10.0);
    const double length = c.at("length").number(1e-4, 10.0);
    shape.kind = ShapeKind::kCylinder;
    shape.size = Eigen::Vector3d(radius, radius, length);
    shape.pose.translation() = Eigen::Vector3d(0, 0, length / 2);
    out.volume_m3 = units::kPi * radius * radius * length;
  } else if (r.has("ellipsoid")) {
    const auto s = r.at("ellipsoid").numbers<3>();
    if (s[0] <= 0 || s[1] <= 0 || s[2] <= 0) r.at("ellipsoid").fail("semi-axes must be > 0");
    shape.kind = ShapeKind::kEllipsoid;
    shape.size = Eigen::Vector3d(s[0], s[1], s[2]);
    shape.pose.translation() = Eigen::Vector3d(0, 0, s[2]);
    out.volume_m3 = 4.0 / 3.0 * units::kPi * s[0] * s[1] * s[2];
  } else {
    const std::string file = r.at("mesh").string();
    if (file.empty()) r.at("mesh").fail("empty mesh path");
    shape.kind = ShapeKind::kMesh;
    const fs::path p(file);
    shape.mesh_file = p.is_absolute() ? file : (fs::path(base_dir) / p).lexically_normal().string();
    if (!fs::exists(shape.mesh_file)) r.at("mesh").fail("mesh file '" + shape.mesh_file + "' does not exist");
    if (r.has("mesh_scale")) shape.mesh_scale = r.at("mesh_scale").number(1e-9, 1e6);
    // Read now, so a bad mesh is bad input of the scenario; the plant reads the file again.
    const MeshLoadResult loaded = load_mesh_file(shape.mesh_file, shape.mesh_scale);
    if (!loaded.ok()) r.at("mesh").fail(loaded.error);
    out.mesh = loaded.mesh;
    out.volume_m3 = compute_mass_properties(loaded.mesh).volume;
  }
  return out;
}

// `lowest_z` is set for an object from a mesh file (its lowest vertex in world z), else left alone.
ObjectConfig read_object(const Reader& r, std::size_t index, const std::string& base_dir, double& lowest_z) {
  r.expect_object({"name", "builtin", "box", "sphere", "cylinder", "ellipsoid", "mesh", "mesh_scale",
                   "mass_kg", "pose", "fixed", "friction", "material"});
  const char* shapes[] = {"builtin", "box", "sphere", "cylinder", "ellipsoid", "mesh"};
  int n_shapes = 0;
  for (const char* s : shapes) n_shapes += r.has(s) ? 1 : 0;
  if (n_shapes != 1) r.fail("give exactly one of builtin, box, sphere, cylinder, ellipsoid, mesh");
  if (r.has("mesh_scale") && !r.has("mesh")) r.at("mesh_scale").fail("only for a mesh");
  const Eigen::Isometry3d pose = r.has("pose") ? read_pose(r.at("pose")) : Eigen::Isometry3d::Identity();
  std::string name = r.has("name") ? r.at("name").string() : std::string();
  ObjectConfig obj;
  if (r.has("builtin")) {
    const Reader b = r.at("builtin");
    const std::string kind = b.string();
    const auto which = builtin_object_from_name(kind);
    if (!which) {
      std::string names;
      for (const auto n : builtin_object_names()) names += (names.empty() ? "" : ", ") + std::string(n);
      b.fail("unknown built-in object '" + kind + "' (" + names + ")");
    }
    obj = make_builtin_object(*which, pose, name);
  } else {
    const ObjectShape parsed = read_shape(r, base_dir);
    const ShapeConfig& shape = parsed.shape;
    const double volume = shape.kind == ShapeKind::kMesh ? 0.0 : parsed.volume_m3;
    obj.parts.push_back(shape);
    obj.pose = pose;
    obj.name = name;
    // Default density of a household object (about 500 kg/m^3) when no mass is given.
    obj.mass_kg = volume > 0 ? std::clamp(500.0 * volume, 0.005, 20.0) : 0.1;
    if (shape.kind == ShapeKind::kMesh && !r.has("mass_kg")) r.fail("a mesh object needs mass_kg");
    if (shape.kind == ShapeKind::kMesh) {
      // A mesh file's lowest vertex, world z.
      lowest_z = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& v : parsed.mesh.vertices)
        lowest_z = std::min(lowest_z, (pose * shape.pose * v).z());
    }
  }
  if (obj.name.empty()) obj.name = "object" + std::to_string(index);
  if (r.has("mass_kg")) obj.mass_kg = r.at("mass_kg").number(1e-4, 1000.0);
  r.opt("fixed", obj.fixed);
  if (r.has("material")) read_material(r.at("material"), obj.material);
  if (r.has("friction")) read_friction(r.at("friction"), obj.material);
  return obj;
}

// Lowest world z of a part: exact for the analytic shapes and in-memory meshes; NaN for a mesh file.
double part_lowest_z(const ShapeConfig& part, const Eigen::Isometry3d& object_pose) {
  const Eigen::Isometry3d w = object_pose * part.pose;
  const Eigen::Vector3d c = w.translation();
  const Eigen::Matrix3d& R = w.linear();
  switch (part.kind) {
    case ShapeKind::kBox:
      return c.z() - 0.5 * (std::fabs(R(2, 0)) * part.size.x() + std::fabs(R(2, 1)) * part.size.y() +
                            std::fabs(R(2, 2)) * part.size.z());
    case ShapeKind::kSphere:
      return c.z() - part.size.x();
    case ShapeKind::kEllipsoid:
      return c.z() - std::sqrt(std::pow(R(2, 0) * part.size.x(), 2) + std::pow(R(2, 1) * part.size.y(), 2) +
                               std::pow(R(2, 2) * part.size.z(), 2));
    case ShapeKind::kCylinder: {
      const double axis_z = R(2, 2);
      const double rim = part.size.x() * std::sqrt(std::max(0.0, 1.0 - axis_z * axis_z));
      return c.z() - 0.5 * part.size.z() * std::fabs(axis_z) - rim;
    }
    case ShapeKind::kMesh: {
      if (!part.mesh_file.empty() || part.mesh.vertices.empty()) return std::nan("");
      double lowest = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector3d& v : part.mesh.vertices) lowest = std::min(lowest, (w * v).z());
      return lowest;
    }
  }
  return std::nan("");
}

IntegratorKind integrator_from(const Reader& r) {
  const std::string k = r.string();
  if (k == "rk3" || k == "runge-kutta-3") return IntegratorKind::kRungeKutta3;
  if (k == "rkm" || k == "runge-kutta-merson") return IntegratorKind::kRungeKuttaMerson;
  if (k == "euler2" || k == "semi-explicit-euler-2") return IntegratorKind::kSemiExplicitEuler2;
  if (k == "cpodes") return IntegratorKind::kCPodes;
  if (k == "verlet") return IntegratorKind::kVerlet;
  r.fail("unknown integrator '" + k + "' (rk3, rkm, euler2, cpodes, verlet)");
}

void read_robot(const Reader& r, Scenario& s) {
  r.expect_object(
      {"tool", "base_pose", "initial_q", "calibration_error", "hand_initial_q", "gripper_initial_opening_m"});
  PlantConfig& p = s.plant;
  if (r.has("tool")) {
    const std::string t = r.at("tool").string();
    if (t == "gripper")
      p.tool = ToolKind::kGripper;
    else if (t == "hand")
      p.tool = ToolKind::kHand;
    else if (t == "none")
      p.tool = ToolKind::kNone;
    else
      r.at("tool").fail("expected gripper, hand or none");
  }
  if (r.has("base_pose")) p.arm.base_pose = read_pose(r.at("base_pose"));
  if (r.has("initial_q")) {
    const auto q = r.at("initial_q").numbers<6>();
    for (std::size_t i = 0; i < q.size(); ++i) {
      if (std::fabs(q[i]) > ur5::kJointLimit)
        r.at("initial_q").at(i).fail("beyond the joint limit +-6.283 rad");
    }
    std::copy(q.begin(), q.end(), p.arm.initial_q.begin());
  }
  if (r.has("calibration_error")) {
    const Reader c = r.at("calibration_error");
    c.expect_object({"joint_offset_rad", "link_length_scale"});
    if (c.has("joint_offset_rad")) {
      const auto v = c.at("joint_offset_rad").numbers<6>();
      for (std::size_t i = 0; i < 6; ++i) {
        if (std::fabs(v[i]) > 0.5) c.at("joint_offset_rad").at(i).fail("joint offset beyond 0.5 rad");
        p.arm.calibration.joint_offset_rad[i] = v[i];
      }
    }
    if (c.has("link_length_scale")) {
      const auto v = c.at("link_length_scale").numbers<6>();
      for (std::size_t i = 0; i < 6; ++i) {
        if (v[i] < 0.8 || v[i] > 1.2) c.at("link_length_scale").at(i).fail("scale outside [0.8, 1.2]");
        p.arm.calibration.link_length_scale[i] = v[i];
      }
    }
  }
  if (r.has("hand_initial_q")) {
    const auto q = r.at("hand_initial_q").numbers<16>();
    for (std::size_t i = 0; i < q.size(); ++i) {
      const auto& lim = allegro::kFingerJoints[i / allegro::kJointsPerFinger][i % allegro::kJointsPerFinger];
      if (q[i] < lim.lower - 1e-9 || q[i] > lim.upper + 1e-9) {
        std::ostringstream o;
        o << "outside the joint limits [" << lim.lower << ", " << lim.upper << "] rad";
        r.at("hand_initial_q").at(i).fail(o.str());
      }
    }
    std::copy(q.begin(), q.end(), p.hand.initial_q.begin());
  }
  if (r.has("gripper_initial_opening_m")) {
    p.gripper.initial_opening_m = r.at("gripper_initial_opening_m").number(0.0, p.gripper.max_opening_m);
  }
}

void read_sensors(const Reader& r, Scenario& s) {
  r.expect_object(
      {"ft", "tactile", "joint_encoder_noise_rad", "hand_position_noise_rad", "gripper_position_noise_m"});
  if (r.has("ft")) {
    const Reader f = r.at("ft");
    f.expect_object({"force_noise_n", "torque_noise_n_m", "offset", "gain_error"});
    f.opt("force_noise_n", s.ft.force_noise_n, 0.0, 100.0);
    f.opt("torque_noise_n_m", s.ft.torque_noise_n_m, 0.0, 10.0);
    if (f.has("offset")) s.ft.offset = f.at("offset").numbers<6>();
    if (f.has("gain_error")) {
      s.ft.gain_error = f.at("gain_error").numbers<6>();
      for (std::size_t i = 0; i < 6; ++i) {
        if (std::fabs(s.ft.gain_error[i]) > 0.5) f.at("gain_error").at(i).fail("gain error beyond +-0.5");
      }
    }
  }
  if (r.has("tactile")) {
    const Reader t = r.at("tactile");
    t.expect_object({"force_noise_n"});
    t.opt("force_noise_n", s.hand.tactile_force_noise_n, 0.0, 10.0);
  }
  r.opt("joint_encoder_noise_rad", s.drive.encoder_noise_rad, 0.0, 0.1);
  r.opt("hand_position_noise_rad", s.hand.position_noise_rad, 0.0, 0.1);
  r.opt("gripper_position_noise_m", s.gripper.position_noise_m, 0.0, 0.01);
}

void read_devices(const Reader& r, Scenario& s) {
  r.expect_object({"arm", "gripper", "hand", "ft"});
  if (r.has("arm")) {
    const Reader a = r.at("arm");
    a.expect_object({"first_node", "heartbeat_ms", "following_error_window_rad", "following_error_timeout_ms",
                     "quick_stop_option", "quick_stop_decel_rad_s2", "abort_connection_option",
                     "saturation_fault_time_s", "servo_bandwidth_hz", "brake_bandwidth_hz", "boot_time_s"});
    Cia402DriveConfig& d = s.drive;
    if (a.has("first_node")) {
      const std::uint64_t n = a.at("first_node").uint(127);
      if (n < 1 || n + 5 > 127) a.at("first_node").fail("nodes first_node..first_node+5 must be in 1..127");
      s.first_node = static_cast<std::uint8_t>(n);
    }
    a.opt_uint("heartbeat_ms", d.heartbeat_ms, 65535);
    a.opt("following_error_window_rad", d.following_error_window_rad, 1e-5, 10.0);
    a.opt_uint("following_error_timeout_ms", d.following_error_timeout_ms, 65535);
    if (a.has("quick_stop_option")) {
      const std::uint64_t o = a.at("quick_stop_option").uint(8);
      if (o != 1 && o != 2 && o != 5 && o != 6) a.at("quick_stop_option").fail("expected 1, 2, 5 or 6");
      d.quick_stop_option = static_cast<std::int16_t>(o);
    }
    a.opt("quick_stop_decel_rad_s2", d.quick_stop_decel_rad_s2, 0.01, 1000.0);
    if (a.has("abort_connection_option"))
      d.abort_connection_option = static_cast<std::int16_t>(a.at("abort_connection_option").uint(3));
    a.opt("saturation_fault_time_s", d.saturation_fault_time_s, 0.0, 100.0);
    a.opt("servo_bandwidth_hz", d.servo_bandwidth_hz, 0.5, 100.0);
    a.opt("brake_bandwidth_hz", d.brake_bandwidth_hz, 0.5, 100.0);
    a.opt("boot_time_s", d.boot_time_s, 0.0, 60.0);
  }
  if (r.has("gripper")) {
    const Reader g = r.at("gripper");
    g.expect_object({"module", "grip_velocity_m_s", "reference_velocity_m_s", "nominal_current_a",
                     "start_referenced", "blocked_time_s", "error_repeat_s"});
    g.opt_uint("module", s.gripper.module, 255);
    g.opt("grip_velocity_m_s", s.gripper.grip_velocity_m_s, 1e-4, 1.0);
    g.opt("reference_velocity_m_s", s.gripper.reference_velocity_m_s, 1e-4, 1.0);
    g.opt("nominal_current_a", s.gripper.nominal_current_a, 0.0, 100.0);
    g.opt("start_referenced", s.gripper.start_referenced);
    g.opt("blocked_time_s", s.gripper.blocked_time_s, 0.001, 10.0);
    g.opt("error_repeat_s", s.gripper.error_repeat_s, 0.0, 3600.0);
  }
  if (r.has("hand")) {
    const Reader h = r.at("hand");
    h.expect_object({"device", "comm_timeout_periods", "tactile"});
    h.opt_uint("device", s.hand.device, 3);
    h.opt_uint("comm_timeout_periods", s.hand.comm_timeout_periods, 100000);
    h.opt("tactile", s.hand.tactile);
  }
  if (r.has("ft")) {
    const Reader f = r.at("ft");
    f.expect_object({"base"});
    if (f.has("base")) {
      const std::uint64_t b = f.at("base").uint(0x7F);
      if (!proto::ati_ft::is_base_clear_of_smp(static_cast<std::uint8_t>(b))) {
        f.at("base").fail("base ids collide with SMP ids (0x3xx/0x5xx/0x7xx)");
      }
      s.ft.base = static_cast<std::uint8_t>(b);
    }
  }
}

void read_grasp(const Reader& r, Scenario& s) {
  r.expect_object({"object", "pre_grasp", "grasp", "width_m", "force_n"});
  GraspSpec& g = s.grasp;
  g.present = true;
  if (!r.has("pre_grasp") || !r.has("grasp")) r.fail("needs pre_grasp and grasp poses");
  if (r.has("object")) g.object = r.at("object").string();
  g.pre_grasp = read_pose(r.at("pre_grasp"));
  g.grasp = read_pose(r.at("grasp"));
  r.opt("width_m", g.width_m, 0.0, 1.0);
  r.opt("force_n", g.force_n, 0.0, 1000.0);
}

void read_camera(const Reader& r, Scenario& s) {
  r.expect_object({"eye", "target", "width", "height", "fx", "fy", "cx", "cy", "baseline_m", "rate_hz",
                   "blur_sigma_px", "exposure_sigma", "noise_sigma", "object_markers",
                   "object_marker_radius_m", "draw_arm"});
  CameraSpec& c = s.camera;
  c.present = true;
  if (r.has("eye")) {
    const auto e = r.at("eye").numbers<3>();
    c.eye = Eigen::Vector3d(e[0], e[1], e[2]);
  }
  if (r.has("target")) {
    const auto t = r.at("target").numbers<3>();
    c.target = Eigen::Vector3d(t[0], t[1], t[2]);
  }
  if ((c.target - c.eye).norm() < 0.05)
    r.at(r.has("target") ? "target" : "eye").fail("eye and target must be >= 5 cm apart");
  double w = c.width, h = c.height;
  r.opt("width", w, 16.0, 8192.0);
  r.opt("height", h, 16.0, 8192.0);
  c.width = static_cast<int>(w);
  c.height = static_cast<int>(h);
  if (c.width != w) r.at("width").fail("must be a whole number of px");
  if (c.height != h) r.at("height").fail("must be a whole number of px");
  c.cx = 0.5 * c.width;
  c.cy = 0.5 * c.height;
  r.opt("fx", c.fx, 1.0, 1e5);
  r.opt("fy", c.fy, 1.0, 1e5);
  r.opt("cx", c.cx, 0.0, c.width);
  r.opt("cy", c.cy, 0.0, c.height);
  r.opt("baseline_m", c.baseline_m, 0.01, 2.0);
  r.opt("rate_hz", c.rate_hz, 0.1, 1000.0);
  r.opt("blur_sigma_px", c.blur_sigma_px, 0.0, 20.0);
  r.opt("exposure_sigma", c.exposure_sigma, 0.0, 1.0);
  r.opt("noise_sigma", c.noise_sigma, 0.0, 100.0);
  r.opt("object_marker_radius_m", c.object_marker_radius_m, 0.003, 0.05);
  r.opt("draw_arm", c.draw_arm);
  if (r.has("object_markers")) {
    const Reader m = r.at("object_markers");
    if (s.grasp.object.empty()) m.fail("needs grasp.object (the markers sit on the grasp object)");
    if (!m.raw().is_array() || m.size() != 3)
      m.fail("expected 3 offsets [x, y, z] (orange, magenta, violet)");
    for (std::size_t i = 0; i < m.size(); ++i) {
      const auto v = m.at(i).numbers<3>();
      c.object_markers.emplace_back(v[0], v[1], v[2]);
    }
  }
}

void read_explore(const Reader& r, Scenario& s) {
  r.expect_object({"object", "box", "steps", "step_s", "interval_steps", "release_after_explore", "hold_s"});
  ExploreSpec& e = s.explore;
  e.present = true;
  if (r.has("object")) e.object = r.at("object").string();
  if (!r.has("box")) r.fail("needs a box {xyz, rpy, size}");
  const Reader b = r.at("box");
  b.expect_object({"xyz", "rpy", "size"});
  if (!b.has("size")) b.fail("needs size");
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  if (b.has("xyz")) {
    const auto x = b.at("xyz").numbers<3>();
    pose.translation() = Eigen::Vector3d(x[0], x[1], x[2]);
  }
  if (b.has("rpy")) {
    const auto a = b.at("rpy").numbers<3>();
    pose.linear() = (Eigen::AngleAxisd(a[2], Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(a[1], Eigen::Vector3d::UnitY()) *
                     Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitX()))
                        .toRotationMatrix();
  }
  const auto sz = b.at("size").numbers<3>();
  for (std::size_t i = 0; i < 3; ++i) {
    if (!(sz[i] > 0.0 && sz[i] <= 2.0)) b.at("size").fail("edges must be in (0, 2] m");
  }
  e.box = pose;
  e.box_size_m = Eigen::Vector3d(sz[0], sz[1], sz[2]);
  r.opt_uint("steps", e.steps, 10'000'000);
  r.opt_uint("interval_steps", e.interval_steps, 10'000'000);
  r.opt("step_s", e.step_s, 0.001, 1.0);
  if (e.steps == 0) r.at("steps").fail("must be > 0");
  if (e.interval_steps == 0) r.at("interval_steps").fail("must be > 0");
  r.opt("release_after_explore", e.release_after_explore);
  r.opt("hold_s", e.hold_s, 0.0, 60.0);
}

}  // namespace

ObjectShape parse_object_part(const json& part, const std::string& source, const std::string& path,
                              const std::string& base_dir) {
  const Reader r(part, path, source);
  r.expect_object({"box", "sphere", "cylinder", "ellipsoid", "mesh", "mesh_scale", "pose"});
  ObjectShape out = read_shape(r, base_dir);
  if (r.has("pose")) out.shape.pose = read_pose(r.at("pose")) * out.shape.pose;
  return out;
}

void parse_object_material(const json& object, const std::string& source, const std::string& path,
                           ContactMaterialConfig& material) {
  const Reader r(object, path, source);
  if (r.has("material")) read_material(r.at("material"), material);
  if (r.has("friction")) read_friction(r.at("friction"), material);
}

Scenario parse_scenario(std::string_view json_text, const std::string& source, const std::string& base_dir) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    std::replace(what.begin(), what.end(), '\n', ' ');
    throw ScenarioError(source + ": not valid JSON: " + what);
  }
  const Reader r(j, "", source);
  r.expect_object({"name", "description", "seed", "duration_s", "tick_s", "robot", "table", "objects",
                   "contact", "integrator", "gravity", "sensors", "devices", "faults", "grasp", "explore",
                   "camera"});
  Scenario s;
  s.source = source;
  s.name = r.has("name") ? r.at("name").string() : fs::path(source).stem().string();
  if (r.has("description")) s.description = r.at("description").string();
  if (r.has("seed")) s.seed = r.at("seed").uint(std::numeric_limits<std::uint64_t>::max());
  r.opt("duration_s", s.duration_s, 0.001, 1e6);
  r.opt("tick_s", s.tick_s, 1e-5, 0.1);
  if (std::fabs(std::round(s.tick_s * 1e9) - s.tick_s * 1e9) > 1e-3)
    r.at("tick_s").fail("must be a whole number of ns");
  if (r.has("robot")) read_robot(r.at("robot"), s);
  if (r.has("table")) {
    const Reader t = r.at("table");
    t.expect_object({"top_z"});
    t.opt("top_z", s.plant.table.top_z, -10.0, 10.0);
  }
  if (r.has("contact")) {
    const Reader c = r.at("contact");
    c.expect_object({"objects", "transition_velocity_m_s"});
    if (c.has("objects")) read_material(c.at("objects"), s.plant.contact.objects);
    c.opt("transition_velocity_m_s", s.plant.contact.transition_velocity_m_s, 1e-6, 1.0);
  }
  if (r.has("objects")) {
    const Reader objs = r.at("objects");
    if (!objs.raw().is_array()) objs.fail("expected an array of objects");
    for (std::size_t i = 0; i < objs.size(); ++i) {
      double mesh_lowest_z = std::nan("");
      ObjectConfig o = read_object(objs.at(i), i, base_dir, mesh_lowest_z);
      // Objects without their own material block take the scenario's default material.
      if (!objs.at(i).has("material") && !objs.at(i).has("friction") && r.has("contact"))
        o.material = s.plant.contact.objects;
      for (const ObjectConfig& other : s.plant.objects) {
        if (other.name == o.name) objs.at(i).fail("duplicate object name '" + o.name + "'");
      }
      // Objects rest on or above the table top (a little contact penetration allowed).
      for (const ShapeConfig& part : o.parts) {
        const double z = part.mesh_file.empty() ? part_lowest_z(part, o.pose) : mesh_lowest_z;
        if (z < s.plant.table.top_z - kTablePenetrationM) {
          std::ostringstream m;
          m << "object '" << o.name << "' reaches z = " << z << " m, below the table top "
            << s.plant.table.top_z << " m (objects must rest on or above it)";
          objs.at(i).fail(m.str());
        }
      }
      s.plant.objects.push_back(std::move(o));
    }
  }
  if (r.has("integrator")) {
    const Reader in = r.at("integrator");
    in.expect_object({"kind", "accuracy", "max_step_s"});
    if (in.has("kind")) s.plant.integrator.kind = integrator_from(in.at("kind"));
    in.opt("accuracy", s.plant.integrator.accuracy, 1e-9, 0.1);
    in.opt("max_step_s", s.plant.integrator.max_step_s, 1e-6, 0.1);
  }
  if (r.has("gravity")) {
    const auto g = r.at("gravity").numbers<3>();
    for (std::size_t i = 0; i < 3; ++i) {
      if (std::fabs(g[i]) > 100.0) r.at("gravity").at(i).fail("must be in [-100, 100] m/s^2");
    }
    s.plant.gravity = Eigen::Vector3d(g[0], g[1], g[2]);
  }
  if (r.has("sensors")) read_sensors(r.at("sensors"), s);
  if (r.has("devices")) read_devices(r.at("devices"), s);
  if (r.has("faults")) {
    const Reader fl = r.at("faults");
    if (!fl.raw().is_array()) fl.fail("expected an array of fault strings");
    for (std::size_t i = 0; i < fl.size(); ++i) {
      const Reader fr = fl.at(i);
      FaultEvent ev;
      std::string error;
      if (!parse_fault(fr.string(), ev, error)) fr.fail(error);
      if (ev.kind == FaultEvent::Kind::kBus) {
        const auto& names = simulator_bus_names();
        if (std::find(names.begin(), names.end(), ev.bus) == names.end()) {
          fr.fail("unknown bus '" + ev.bus + "' (arm, hand, tool, host)");
        }
      }
      s.faults.push_back(std::move(ev));
    }
  }
  if (r.has("grasp")) read_grasp(r.at("grasp"), s);
  if (s.grasp.present && !s.grasp.object.empty()) {
    bool found = false;
    for (const ObjectConfig& o : s.plant.objects) found = found || o.name == s.grasp.object;
    if (!found) r.at("grasp").at("object").fail("no object named '" + s.grasp.object + "'");
  }
  if (r.has("explore")) read_explore(r.at("explore"), s);
  if (r.has("camera")) read_camera(r.at("camera"), s);
  if (s.explore.present && !s.explore.object.empty()) {
    bool found = false;
    for (const ObjectConfig& o : s.plant.objects) found = found || o.name == s.explore.object;
    if (!found) r.at("explore").at("object").fail("no object named '" + s.explore.object + "'");
  }
  return s;
}

Scenario load_scenario_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot open: " + std::string(std::strerror(errno)));
  std::ostringstream text;
  text << in.rdbuf();
  const fs::path p(path);
  return parse_scenario(text.str(), path, p.has_parent_path() ? p.parent_path().string() : std::string("."));
}

std::string scenario_dir() {
  return hal::scenario_dir();
}

Scenario load_scenario(const std::string& name_or_path) {
  const bool is_path = name_or_path.find('/') != std::string::npos ||
                       (name_or_path.size() > 5 && name_or_path.substr(name_or_path.size() - 5) == ".json");
  if (is_path) return load_scenario_file(name_or_path);
  const fs::path p = fs::path(scenario_dir()) / (name_or_path + ".json");
  if (!fs::exists(p)) {
    throw ScenarioError(name_or_path + ": no such scenario in " + scenario_dir() +
                        " (gripkit-sim --list-scenarios)");
  }
  return load_scenario_file(p.string());
}

std::vector<ScenarioInfo> list_scenarios(const std::string& dir) {
  const std::string d = dir.empty() ? scenario_dir() : dir;
  std::vector<ScenarioInfo> out;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(d, ec)) {
    if (!e.is_regular_file() || e.path().extension() != ".json") continue;
    ScenarioInfo info;
    info.path = e.path().string();
    info.name = e.path().stem().string();
    try {
      const Scenario s = load_scenario_file(info.path);
      info.description = s.description;
    } catch (const ScenarioError& err) {
      info.description = std::string("(invalid: ") + err.what() + ")";
    }
    out.push_back(std::move(info));
  }
  std::sort(out.begin(), out.end(),
            [](const ScenarioInfo& a, const ScenarioInfo& b) { return a.name < b.name; });
  return out;
}

}  // namespace gk::sim
