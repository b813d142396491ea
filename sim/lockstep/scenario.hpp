#pragma once
// Scenarios: what the simulator builds and runs, loaded from JSON files (config/scenarios/*.json,
// format in docs/simulator.md). A scenario is the plant configuration (robot with gripper or hand,
// objects and their poses, contact, integrator, calibration errors), the device settings (sensor
// noise, CiA 402 drive parameters, gripper/hand/F-T options), a seed, a duration, a list of injected
// faults and a `grasp` block for the firmware scenario runner.
//
// Errors: every loader function throws ScenarioError with one line "FILE: FIELD: problem"; unknown
// fields are errors (they are usually typos). Not real-time code.

#include <Eigen/Geometry>
#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "hal/backends/inproc/fault.hpp"
#include "hal/base/time.hpp"
#include "sim/devices/allegro_hand.hpp"
#include "sim/devices/ati_ft_sensor.hpp"
#include "sim/devices/cia402_drive.hpp"
#include "sim/devices/smp_gripper.hpp"
#include "sim/lockstep/fault_spec.hpp"
#include "sim/plant/plant_config.hpp"

namespace gk::sim {

class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One injected fault, written KIND[:TARGET]@START[-STOP][:PARAM] (fault_spec.hpp; times in seconds):
//   bus faults (on an in-process bus; TARGET = BUS or BUS.NODE, NODE an endpoint name or number):
//     drop:arm@1.0:0.1        every receiver on bus arm loses each frame with probability 0.1
//     burst:hand@2.0:0.05     every delivery on bus hand lost for 0.05 s (PARAM = duration)
//     delay:tool@1.0:0.002    deliveries 2 ms late (PARAM = delay in s)
//     duplicate:arm.3@1.0:0.5 node 3 receives each frame twice with probability 0.5
//     corrupt:arm@1.0:0.01    one payload bit flipped with probability 0.01
//     errors:arm.5@1.0:0.2    node 5's transmissions destroyed by error frames with probability 0.2
//     busoff:tool.ft@3.0      the F/T node (or every node) goes bus-off once at 3.0 s and recovers by
//                             itself (ISO 11898-1: 128 x 11 recessive bits, 1.4 ms at 1 Mbit/s)
//     busoff:tool.ft@3.0:0.5  ... and stays bus-off for 0.5 s (no automatic recovery; restarted at 3.5 s)
//     babble:arm@1.0-1.5:0x000  a phantom node (or TARGET) floods identifier PARAM
//     silent:arm.5@2.0        node 5's transmissions never reach the wire (PARAM = duration)
//   device faults:
//     estop@4.0[:DURATION]    the emergency-stop line of every device is active from 4.0 s
//                             (for DURATION s, default: until the end)
//     reboot:arm.5@6.0        the device (or every device on the bus: reboot:arm) is power-cycled at
//                             6.0 s: volatile state lost, CANopen nodes send a new boot-up message
// START-STOP bounds any fault; otherwise it lasts to the end (a busoff without duration is one bus-off).
struct FaultEvent {
  enum class Kind : std::uint8_t { kBus, kEmergencyStop, kReboot };
  std::string text;  // as written
  Kind kind = Kind::kBus;
  std::string bus;     // kBus, kReboot
  std::string target;  // endpoint name or number on `bus`; empty = all endpoints (or a phantom babbler)
  hal::inproc::FaultSpec spec;  // kBus; spec.target is resolved by the simulator
  TimeNs start_ns = 0;
  TimeNs stop_ns = hal::inproc::kForever;
};
// Parses one fault. Returns false and sets `error` (one line) for anything malformed, including an
// unknown KIND. Bus names are not checked here.
bool parse_fault(std::string_view text, FaultEvent& out, std::string& error);
// PARAM in plain seconds (scenario files), or also with a unit suffix "5ms" / "2s" (the command line).
enum class FaultUnits : std::uint8_t { kSeconds, kSecondsOrSuffix };
bool parse_fault(std::string_view text, FaultUnits units, FaultEvent& out, std::string& error);

// The grasp the firmware scenario runner executes: TCP poses in world, gripper width and force.
struct GraspSpec {
  bool present = false;
  std::string object;  // name of the object to grasp (may be empty)
  Eigen::Isometry3d pre_grasp = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d grasp = Eigen::Isometry3d::Identity();
  double width_m = 0.0;  // expected opening at the object (0 = unknown)
  double force_n = 0.0;  // grip force
};

// Tactile exploration (host side in sim/scenarios/explore): the rough object box the host starts the
// firmware's exploration with (base = world frame of the plant here: the arm base sits at the origin unless
// robot.base_pose moves it; the host converts), the budget and the supervisor's interval in control steps
// (of step_s virtual seconds each, 0.04 s by default), and whether the fixed object is released after
// exploration so a grasp can lift it.
struct ExploreSpec {
  bool present = false;
  std::string object;                                     // object explored and grasped (may be empty)
  Eigen::Isometry3d box = Eigen::Isometry3d::Identity();  // box centre and axes, world frame
  Eigen::Vector3d box_size_m = Eigen::Vector3d::Zero();   // edge lengths along the box axes
  std::uint32_t steps = 2000;                             // exploration budget, control steps
  double step_s = 0.04;                // one control step of the firmware-in-loop run, virtual s
  std::uint32_t interval_steps = 100;  // between two attractor updates
  bool release_after_explore = false;  // unfix the object before the grasp
  double hold_s = 2.0;                 // lifted and held this long = success
};

// The stereo head for visual servoing (`camera` block; producer in
// sim/scenarios/vision/vision_producer): a pinhole pair at `eye` looking at `target` (world, image up = world
// z), the right camera `baseline_m` to the left camera's +x. Rendering settings as
// sim/devices/stereo_camera.hpp.
struct CameraSpec {
  bool present = false;
  Eigen::Vector3d eye = Eigen::Vector3d(0.0, -0.6, 0.8);
  Eigen::Vector3d target = Eigen::Vector3d(0.45, 0.1, 0.1);
  int width = 640, height = 480;
  double fx = 800.0, fy = 800.0, cx = 320.0, cy = 240.0;  // px
  double baseline_m = 0.12;
  double rate_hz = 30.0;
  double blur_sigma_px = 0.8;
  double exposure_sigma = 0.05;
  double noise_sigma = 2.0;  // 8-bit DN
  // Optional object-marker constellation (`object_markers`: 3 offsets, m, in the grasp object's frame):
  // orange, magenta and violet balls of radius object_marker_radius_m fixed to grasp.object; empty = none.
  std::vector<Eigen::Vector3d> object_markers;
  double object_marker_radius_m = 0.012;
  bool draw_arm = false;  // coarse arm links in the images (sim::StereoCameraConfig::draw_arm)
};

struct Scenario {
  std::string name;         // file stem unless given
  std::string description;  // one line (gripkit-sim --list-scenarios)
  std::string source;       // file it was loaded from, or "<memory>"
  std::uint64_t seed = 1;
  double duration_s = 10.0;
  double tick_s = 0.001;
  PlantConfig plant;
  // Device settings. The arm's drives are `drive` with node = first_node + joint, joint = 0..5.
  std::uint8_t first_node = 3;
  Cia402DriveConfig drive;
  SmpGripperConfig gripper;
  AllegroHandConfig hand;
  AtiFtSensorConfig ft;
  std::vector<FaultEvent> faults;
  GraspSpec grasp;
  ExploreSpec explore;
  CameraSpec camera;
};

// One part of an object as scenario objects write it: exactly one of box [x, y, z] (full extents), sphere
// RADIUS, cylinder {radius, length} (axis z), ellipsoid [a, b, c] (semi-axes) or mesh "FILE" (+ mesh_scale),
// with the part's origin at the centre of the shape's bottom (a mesh keeps its file's origin).
struct ObjectShape {
  ShapeConfig shape;     // shape.pose: the shape in the part's (or object's) frame
  double volume_m3 = 0;  // enclosed volume (a mesh: of its loaded, scaled surface)
  SurfaceMesh mesh;      // a mesh file's loaded, scaled surface; empty for the other shapes
};
// One entry of an object's part list: the shape keys above and an optional pose {xyz, rpy} of the part in
// the object frame (composed into shape.pose). `path` names the entry in errors ("parts[2]"); mesh paths
// are relative to `base_dir`. Throws ScenarioError "SOURCE: PATH.FIELD: problem"; unknown keys are errors.
ObjectShape parse_object_part(const nlohmann::json& part, const std::string& source, const std::string& path,
                              const std::string& base_dir);
// The "material" block and the "friction" field (a number, or {mu_static, mu_dynamic, mu_viscous}) of an
// object entry, as in scenarios, applied to `material` when present (material first). Other keys of
// `object` are not checked here.
void parse_object_material(const nlohmann::json& object, const std::string& source, const std::string& path,
                           ContactMaterialConfig& material);

// The bus names of the simulator (docs/simulator.md): arm (CiA 402 drives), hand (Allegro), tool
// (SMP gripper + F/T sensor), host (host link, no emulated device).
const std::vector<std::string>& simulator_bus_names();

// Parses scenario JSON. `source` names it in errors; mesh paths are relative to `base_dir`.
Scenario parse_scenario(std::string_view json_text, const std::string& source,
                        const std::string& base_dir = ".");
Scenario load_scenario_file(const std::string& path);
// A scenario by name (searched in scenario_dir()) or by file path (anything with a '/' or ending in .json).
Scenario load_scenario(const std::string& name_or_path);

// $GRIPKIT_SCENARIO_DIR if set, else the config directory's scenarios/ (hal/platform/data_dir.hpp).
std::string scenario_dir();
struct ScenarioInfo {
  std::string name;
  std::string description;
  std::string path;
};
// Every *.json in `dir` (default scenario_dir()), sorted by name; files that fail to load are listed
// with the error as description.
std::vector<ScenarioInfo> list_scenarios(const std::string& dir = {});

}  // namespace gk::sim
