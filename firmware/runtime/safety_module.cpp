#include "firmware/runtime/safety_module.hpp"

#include "firmware/runtime/conversions.hpp"
#include "firmware/runtime/fault_codes.hpp"

namespace gk::fw {
namespace {

BusState to_bus_state(hal::BusErrorState s) {
  switch (s) {
    case hal::BusErrorState::kErrorActive:
      return BusState::kActive;
    case hal::BusErrorState::kErrorWarning:
      return BusState::kWarning;
    case hal::BusErrorState::kErrorPassive:
      return BusState::kPassive;
    case hal::BusErrorState::kBusOff:
      return BusState::kBusOff;
  }
  return BusState::kActive;
}

DeviceHeartbeat heartbeat_of(const hal::DeviceHealth& h, TimeNs now) {
  DeviceHeartbeat hb;
  hb.heard = h.last_rx_ns != 0;
  hb.last_rx_ns = hb.heard ? now - h.rx_age_ns : 0;
  return hb;
}

// The external index for a grasp failure a device or an input caused; 0 for the other reasons.
std::uint8_t grasp_failure_index(GraspReason r) {
  switch (r) {
    case GraspReason::kGripperFault:
    case GraspReason::kGripperTimeout:
      return kExternalGraspGripper;
    case GraspReason::kVisionLost:
    case GraspReason::kRefineFailed:
      return kExternalGraspVision;
    case GraspReason::kTrajectoryFailed:
    case GraspReason::kStepTimeout:
      return kExternalGraspArm;
    default:
      return 0;
  }
}

}  // namespace

Status SafetyModule::configure(const SafetyConfig& config, const SafetyDevices& devices, Topics& topics,
                               DurationNs reset_settle_ns, DurationNs unexplained_grace_ns) {
  const Status s = supervisor_.configure(config);
  if (s != Status::kOk) return s;
  dev_ = devices;
  topics_ = &topics;
  reset_sub_.bind(topics.reset);
  execution_end_sub_.bind(topics.execution_end);
  reset_settle_ns_ = reset_settle_ns;
  unexplained_grace_ns_ = unexplained_grace_ns;
  return Status::kOk;
}

void SafetyModule::watch_grasp_outcome(TimeNs now, std::size_t latched) {
  const SequencerOutput& seq = topics_->sequencer.latest();
  const bool final = seq.outcome != GraspOutcome::kNone && seq.outcome != GraspOutcome::kRunning;
  if (final && seq.command_id != 0 && seq.command_id != outcome_seen_id_) {
    outcome_seen_id_ = seq.command_id;
    const std::uint8_t index = grasp_failure_index(seq.reason);
    if (index != 0 && latched == 0) expect_explanation(now, index, static_cast<std::uint16_t>(seq.reason));
  }
  ExecutionEnd end;
  if (execution_end_sub_.update(end) && end.disturbed_link != 0 && latched == 0 &&
      (end.outcome == hal::ExploreOutcome::kLost || end.outcome == hal::ExploreOutcome::kFailed)) {
    expect_explanation(now, end.disturbed_link, static_cast<std::uint16_t>(end.reason));
  }
  if (unexplained_pending_ && last_fault_total_ != unexplained_fault_total_)
    unexplained_pending_ = false;  // explained
}

void SafetyModule::expect_explanation(TimeNs now, std::uint8_t index, std::uint16_t reason) {
  unexplained_pending_ = true;
  unexplained_deadline_ns_ = now + unexplained_grace_ns_;
  unexplained_fault_total_ = last_fault_total_;
  unexplained_index_ = index;
  unexplained_reason_ = reason;
}

int SafetyModule::faulted_device(std::uint16_t* device_error) const {
  const hal::DeviceHealth* h[] = {
      dev_.arm ? &dev_.arm->health() : nullptr, dev_.gripper ? &dev_.gripper->health() : nullptr,
      dev_.ft ? &dev_.ft->health() : nullptr, dev_.hand ? &dev_.hand->health() : nullptr};
  for (int i = 0; i < 4; ++i) {
    if (h[i] && h[i]->state == hal::DeviceState::kFault) {
      *device_error = h[i]->error_code;
      return i;
    }
  }
  return -1;
}

void SafetyModule::run(const Tick& tick) {
  const TimeNs now = tick.now_ns;
  ResetRequest reset;
  if (reset_sub_.update(reset)) {
    if (dev_.arm) dev_.arm->fault_reset();
    if (dev_.gripper && dev_.gripper->feedback().error) dev_.gripper->ack();
    hand_restarting_ = dev_.hand && dev_.hand->health().state == hal::DeviceState::kFault;
    if (dev_.hand) dev_.hand->fault_reset();
    reset_pending_ = true;
    reset_deadline_ns_ = now + reset_settle_ns_;
  }

  SafetyInput in;
  if (dev_.arm)
    in.devices[static_cast<std::size_t>(DeviceSlot::kArm)] = heartbeat_of(dev_.arm->health(), now);
  if (dev_.gripper)
    in.devices[static_cast<std::size_t>(DeviceSlot::kGripper)] = heartbeat_of(dev_.gripper->health(), now);
  if (dev_.ft)
    in.devices[static_cast<std::size_t>(DeviceSlot::kFtSensor)] = heartbeat_of(dev_.ft->health(), now);
  if (dev_.hand)
    in.devices[static_cast<std::size_t>(DeviceSlot::kHand)] = heartbeat_of(dev_.hand->health(), now);

  if (dev_.arm) {
    const hal::ArmFeedback& fb = dev_.arm->feedback();
    in.q = to_joint_vec(fb.position_rad);
    in.qd = to_joint_vec(fb.velocity_rad_s);
    in.joints_valid = fb.last_update_ns != 0 && !fb.stale;
  }
  if (dev_.ft) {
    const hal::FtFeedback& fb = dev_.ft->feedback();
    const CollisionOutput& c = topics_->collision.latest();
    if (c.tared) {
      in.ft_force_n = c.force_n;
      in.ft_torque_nm = c.torque_nm;
    } else {
      in.ft_force_n = to_vec3(fb.wrench.force_n);
      in.ft_torque_nm = to_vec3(fb.wrench.torque_nm);
    }
    in.ft_valid = fb.last_update_ns != 0 && !fb.stale;
  }
  if (dev_.host) {
    const hal::DeviceHealth& h = dev_.host->health();
    in.host.heard = h.last_rx_ns != 0;
    in.host.last_rx_ns = h.last_rx_ns;
  }
  for (std::size_t b = 0; b < kMaxBuses; ++b) {
    in.buses[b] = dev_.buses[b] ? to_bus_state(dev_.buses[b]->error_state().state) : BusState::kActive;
  }
  const TrajectoryOutput& traj = topics_->trajectory.latest();
  in.arm_at_rest = dev_.arm == nullptr || traj.phase == TrajectoryPhase::kHolding;

  std::uint16_t device_error = 0;
  const int faulted = faulted_device(&device_error);
  watch_grasp_outcome(now, topics_->safety.latest().latched.size());
  bool raised_unexplained = false;
  if (faulted >= 0) {
    in.external_fault = true;
    in.external_index = static_cast<std::uint8_t>(faulted);
  } else if (dev_.ft && dev_.ft->feedback().saturated) {
    in.external_fault = true;
    in.external_index = kExternalFtSaturated;
  } else if (unexplained_pending_ && now >= unexplained_deadline_ns_) {
    in.external_fault = true;
    in.external_index = unexplained_index_;
    unexplained_pending_ = false;
    raised_unexplained = true;
  }
  // A hand brought up again by this reset must deliver its positions first, or the reset would be refused.
  if (hand_restarting_) {
    const hal::DeviceState hs = dev_.hand->health().state;
    hand_restarting_ = hs != hal::DeviceState::kOperational && hs != hal::DeviceState::kStale;
  }
  if (reset_pending_ && ((faulted < 0 && !hand_restarting_) || now >= reset_deadline_ns_)) {
    reset_pending_ = false;
    in.reset_request_id = ++supervisor_reset_id_;
  } else {
    in.reset_request_id = supervisor_reset_id_;
  }

  const SafetyOutput out = supervisor_.step(tick, in);
  topics_->safety.publish(out, now);

  // Report each newly latched fault once (the latched list restarts after a reset).
  if (out.latched.size() < reported_) reported_ = 0;
  while (reported_ < out.latched.size()) {
    const FaultRecord& r = out.latched[reported_++];
    hal::FaultReport rep;
    rep.code = fault_code(r.code, r.index);
    rep.device = device_of(r);
    rep.detail = r.index;
    rep.device_error = r.code == FaultCode::kExternal && r.index < kExternalFtSaturated ? device_error : 0;
    if (raised_unexplained && r.code == FaultCode::kExternal && r.index == in.external_index) {
      rep.device_error = unexplained_reason_;
    }
    rep.time_ns = r.time_ns;
    if (dev_.host && dev_.host->send(rep) == Status::kOk) {
      ++reports_sent_;
    } else {
      ++reports_dropped_;
    }
  }
  last_fault_total_ = out.fault_total;
}

}  // namespace gk::fw
