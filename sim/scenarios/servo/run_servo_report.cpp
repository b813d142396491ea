#include "sim/scenarios/servo/run_servo_report.hpp"

#include <Eigen/Geometry>

namespace gk::sim {

void enable_servo_for(const sim::Scenario& scenario, fw::Params& params) {
  if (scenario.camera.present && scenario.grasp.present) params.servo.enabled = true;
}

std::string apply_servo_mode(const std::string& mode, bool explicit_config, const sim::Scenario& scenario,
                             fw::Params& params) {
  if (mode == "on") {
    params.servo.enabled = true;
  } else if (mode == "off") {
    params.servo.enabled = false;
  } else if (mode == "auto") {
    if (!explicit_config) enable_servo_for(scenario, params);
  } else {
    return "--servo: '" + mode + "' is not one of auto, on, off";
  }
  return "";
}

ServoReport::ServoReport(sim::HilSession& session) : session_(session) {
  previous_ = session.loop().host_task();
  session.loop().set_host_task(this);
}

ServoReport::~ServoReport() {
  if (session_.loop().host_task() == this) session_.loop().set_host_task(previous_);
}

double ServoReport::tcp_error_m(const Eigen::Vector3d& target) const {
  return (session_.sim().plant().tcp_pose().translation() - target).norm();
}

double ServoReport::tcp_error_rad() const {
  const Eigen::Quaterniond a(session_.sim().plant().tcp_pose().rotation());
  const Eigen::Quaterniond b(session_.scenario().grasp.grasp.rotation());
  return a.angularDistance(b);
}

void ServoReport::tick(const Tick& tick, host::link::HostLinkClient& host) {
  if (previous_) previous_->tick(tick, host);
  // The phase the firmware published in its last tick (this task runs before the next one).
  const fw::SequencerPhase p = session_.firmware().topics().sequencer.latest().phase;
  if (p == last_) return;
  const double t = to_seconds(tick.now_ns);
  const sim::GraspSpec& g = session_.scenario().grasp;
  if (last_ == fw::SequencerPhase::kApproach && !open_loop_m_) {
    const fw::GraspSequencer& seq = session_.firmware().sequencer_module().sequencer();
    const bool standoff =
        seq.config().visual_servo_enabled && seq.state().command.type == fw::GraspType::kPinch;
    const Eigen::Vector3d dir = (g.grasp.translation() - g.pre_grasp.translation()).normalized();
    const Eigen::Vector3d aim =
        g.grasp.translation() - (standoff ? seq.config().refine_standoff_m : 0.0) * dir;
    open_loop_m_ = tcp_error_m(aim);
  }
  if (p == fw::SequencerPhase::kServo && !refine_start_s_) refine_start_s_ = t;
  if (last_ == fw::SequencerPhase::kServo && !refine_end_s_) {
    refine_end_s_ = t;
    servo_m_ = tcp_error_m(g.grasp.translation());
    servo_rad_ = tcp_error_rad();
    end_phase_ = fw::to_string(p);
    if (p == fw::SequencerPhase::kClose && refine_start_s_) converge_s_ = t - *refine_start_s_;
  }
  last_ = p;
}

void ServoReport::write(nlohmann::json& j) const {
  auto put = [&j](const char* key, const std::optional<double>& v) {
    if (v) {
      j[key] = *v;
    } else {
      j[key] = nullptr;
    }
  };
  put("open_loop_error_m", open_loop_m_);
  put("servo_error_m", servo_m_);
  put("servo_error_rad", servo_rad_);
  put("converge_s", converge_s_);
  nlohmann::json s;
  s["enabled"] = session_.firmware().params().servo.enabled;
  s["refine_start_s"] = refine_start_s_ ? nlohmann::json(*refine_start_s_) : nlohmann::json(nullptr);
  s["refine_end_s"] = refine_end_s_ ? nlohmann::json(*refine_end_s_) : nlohmann::json(nullptr);
  s["end_phase"] = end_phase_;
  s["refine_standoff_m"] = session_.firmware().sequencer_module().sequencer().config().refine_standoff_m;
  j["servo"] = s;
}

std::unique_ptr<ServoReport> attach_servo_report(sim::HilSession& session) {
  if (!session.scenario().grasp.present) return nullptr;
  return std::make_unique<ServoReport>(session);
}

}  // namespace gk::sim
