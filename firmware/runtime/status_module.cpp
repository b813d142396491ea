#include "firmware/runtime/status_module.hpp"

#include "firmware/runtime/conversions.hpp"
#include "firmware/runtime/fault_codes.hpp"

namespace gk::fw {
namespace {

std::uint16_t saturate16(std::uint32_t v) {
  return v > 0xFFFFu ? static_cast<std::uint16_t>(0xFFFFu) : static_cast<std::uint16_t>(v);
}

}  // namespace

void StatusModule::run(const Tick& tick) {
  const SequencerOutput& seq = topics_->sequencer.latest();
  const SafetyOutput& safety = topics_->safety.latest();
  const HostGrasp& grasp = topics_->grasp_command.latest();

  hal::StatusReport s;
  s.time_ns = tick.now_ns;
  s.command_id = grasp.host_id;
  s.phase = to_wire(seq.phase);
  if (safety.state == SafetyState::kStopping || safety.state == SafetyState::kHolding)
    s.phase = hal::SequencerPhase::kFault;
  s.outcome = to_wire(seq.outcome);
  s.reason = to_wire(seq.reason);
  s.active_faults = static_cast<std::uint16_t>(safety.latched.size());
  s.first_fault_code =
      safety.latched.empty() ? 0 : fault_code(safety.latched[0].code, safety.latched[0].index);
  if (seq.phase == SequencerPhase::kLift || seq.phase == SequencerPhase::kVerify) {
    const TrajectoryOutput& traj = topics_->trajectory.latest();
    s.lift_height_m = traj.tcp_target.position.z() - grasp.command.grasp.position.z();
  }
  const hal::HostLinkAuth auth = host_->auth();
  s.session = auth.session;
  s.host_counter = auth.host_counter;
  s.rejected_bad_mac = saturate16(auth.bad_mac);
  s.rejected_stale_counter = saturate16(auth.stale_counter);
  s.rejected_wrong_session = saturate16(auth.wrong_session);
  status_ = s;
  if (host_->send(s) == Status::kOk) {
    ++sent_;
  } else {
    ++dropped_;
  }

  hal::Telemetry t;
  t.time_ns = tick.now_ns;
  if (src_.arm) t.arm_position_rad = src_.arm->feedback().position_rad;
  if (src_.gripper) {
    t.gripper_opening_m = src_.gripper->feedback().opening_m;
    t.gripper_force_n = src_.gripper->feedback().force_n;
  }
  if (src_.ft) t.wrench = src_.ft->feedback().wrench;
  if (host_->send(t) == Status::kOk) {
    ++sent_;
  } else {
    ++dropped_;
  }
}

}  // namespace gk::fw
