#include "firmware/runtime/hand_module.hpp"

#include <cmath>

#include "firmware/runtime/conversions.hpp"
#include "firmware/runtime/fault_codes.hpp"

namespace gk::fw {
namespace {

using hal::ExploreOutcome;
using hal::ExplorePhase;
using hal::ExploreReason;

ExploreReason to_reason(BoxReason r) {
  switch (r) {
    case BoxReason::kOk:
      return ExploreReason::kNone;
    case BoxReason::kNonFinite:
      return ExploreReason::kBoxNonFinite;
    case BoxReason::kBadOrientation:
      return ExploreReason::kBoxBadOrientation;
    case BoxReason::kEmpty:
      return ExploreReason::kBoxEmpty;
    case BoxReason::kInverted:
      return ExploreReason::kBoxInverted;
    case BoxReason::kOutOfWorkspace:
      return ExploreReason::kBoxOutsideWorkspace;
    case BoxReason::kNotConfigured:
      return ExploreReason::kHandNotReady;
  }
  return ExploreReason::kHandNotReady;
}

ExplorePhase to_phase(FieldMode m) {
  switch (m) {
    case FieldMode::kSmallReconfiguration:
      return ExplorePhase::kSmallReconfiguration;
    case FieldMode::kLargeReconfiguration:
      return ExplorePhase::kLargeReconfiguration;
    case FieldMode::kExhausted:
      return ExplorePhase::kExhausted;
    default:
      return ExplorePhase::kExploring;
  }
}

constexpr std::int32_t kReleaseFactor = 4;  // a contact ends after 4 x contact_debounce_ticks without touch

// Exploring with the TCP in the field (to become explore.* parameters; tuned on the explore scenarios).

bool is_exploring(ExplorePhase p) {
  return p == ExplorePhase::kExploring || p == ExplorePhase::kSmallReconfiguration ||
         p == ExplorePhase::kLargeReconfiguration || p == ExplorePhase::kExhausted;
}

bool is_executing(ExplorePhase p) {
  return p == ExplorePhase::kApproach || p == ExplorePhase::kClose || p == ExplorePhase::kLift ||
         p == ExplorePhase::kHold;
}

Vec3 v3(const std::array<double, 3>& a) {
  return Vec3(a[0], a[1], a[2]);
}

}  // namespace

Status HandModule::configure(const Params& params, hal::Hand& hand, hal::HostLink* host, hal::Arm* arm,
                             Topics& topics) {
  const ExploreParams& e = params.explore;
  PotentialFieldControllerConfig c;
  c.field.softening_m = e.softening_m;
  c.field.grid_spacing_m = e.grid_spacing_m;
  c.field.max_grid_attractors = static_cast<std::uint32_t>(e.max_grid_attractors);
  c.field.contact_charge = e.contact_charge;
  c.field.workspace_min_m = v3(e.workspace_min_m);
  c.field.workspace_max_m = v3(e.workspace_max_m);
  for (std::size_t k = 0; k < static_cast<std::size_t>(kRcpFingertips); ++k) {
    c.field.gain[k] = e.fingertip_gain;
    c.field.max_speed_m_s[k] = e.fingertip_max_speed_m_s;
  }
  // The TCP is a control point of the field (explore.tcp_field_gain), carries the fingers (follows their mean
  // velocity) and stays above its floor; the fingertips stay above theirs.
  c.field.gain[kRcpTcp] = e.tcp_field_gain;
  c.field.tcp_follow = e.tcp_follow;
  c.field.tcp_tangential_to_tips = false;
  c.field.max_speed_m_s[kRcpTcp] = e.tcp_max_speed_m_s;
  c.field.reconfiguration.stall_tcp_speed_m_s = e.stall_speed_m_s;
  c.field.reconfiguration.stall_rcp_speed_m_s = e.stall_speed_m_s;
  c.field.reconfiguration.stall_time_s = e.stall_time_s;
  c.field.reconfiguration.small_duration_s = e.small_duration_s;
  c.field.speed_window_s = e.stall_window_s;
  c.field.reconfiguration.max_small_failures = e.max_small_failures;
  c.vmc.arm_q_min = to_joint_vec(params.arm.joint_min_rad);
  c.vmc.arm_q_max = to_joint_vec(params.arm.joint_max_rad);
  c.vmc.torque_limit_nm = params.hand.torque_limit;
  c.vmc.arm_weight = e.arm_weight;
  c.vmc.kp_nm_per_rad = HandJointVec::Constant(e.joint_kp_nm_per_rad);
  c.vmc.kd_nm_s_per_rad = HandJointVec::Constant(e.joint_kd_nm_s_per_rad);
  c.min_contact_force_n = e.min_contact_force_n;
  if (controller_.configure(c) != Status::kOk) return Status::kInvalid;

  params_ = e;
  hand_ = &hand;
  host_ = host;
  arm_ = arm;
  topics_ = &topics;
  explore_sub_.bind(topics.explore);
  reset_sub_.bind(topics.reset);
  batch_period_ns_ = ms(e.batch_period_ms);
  status_period_ns_ = ms(e.status_period_ms);

  phase_ = ExplorePhase::kIdle;
  status_ = hal::ExploreStatus{};
  status_dirty_ = true;
  last_status_ns_ = 0;
  field_started_ = false;
  have_out_ = false;
  out_ = PotentialFieldControllerOutputs{};
  small_base_ = large_base_ = contacts_base_ = 0;
  touch_ticks_ = {};
  miss_ticks_ = {};
  execution_.configure(e, controller_.vmc().hand());
  arm_gap_.configure(static_cast<DurationNs>(std::llround(2.5e9 / params.arm.sync_rate_hz)));
  hand_gap_.configure(static_cast<DurationNs>(std::llround(2.5e6 * params.hand.period_ms)));
  disturbed_link_ = 0;
  end_pending_ = false;
  seen_ = {};
  have_streamed_ = {};
  queue_head_ = queue_count_ = 0;
  batches_sent_ = contacts_sent_ = contacts_dropped_ = contacts_merged_ = stream_refusals_ = 0;
  return Status::kOk;
}

void HandModule::reject(std::uint32_t id, ExploreReason reason) {
  status_.command_id = id;
  status_.outcome = ExploreOutcome::kRejected;
  status_.reason = reason;
  status_dirty_ = true;
}

void HandModule::finish(ExploreOutcome outcome, ExploreReason reason) {
  status_.outcome = outcome;
  status_.reason = reason;
  status_dirty_ = true;
  if (is_executing(phase_)) {
    execution_end_ = ExecutionEnd{status_.command_id, outcome, reason, disturbed_link_};
    end_pending_ = true;
  }
}

void HandModule::watch_links(bool hand_ok, bool arm_ok) {
  const bool arm_gap = arm_ && arm_gap_.update(arm_->feedback().last_update_ns);
  const bool hand_gap = hand_gap_.update(hand_->feedback().last_update_ns);
  if (!is_executing(phase_) || disturbed_link_ != 0) return;
  if (arm_gap || !arm_ok) {
    disturbed_link_ = kExternalGraspArm;
  } else if (hand_gap || !hand_ok) {
    disturbed_link_ = kExternalGraspHand;
  }
}

void HandModule::enter(ExplorePhase p, const Tick& tick) {
  if (p != phase_) status_dirty_ = true;
  if (is_exploring(phase_) || is_executing(phase_)) {
    if (!is_exploring(p) && !is_executing(p) && arm_ && params_.arm_enabled) {
      topics_->arm_stream.publish(ArmStream{false, JointVec::Zero(), tick.now_ns}, tick.now_ns);
    }
  }
  phase_ = p;
  phase_start_ns_ = tick.now_ns;
}

void HandModule::handle(const hal::ExploreCommand& c, const Tick& tick) {
  const hal::HandFeedback& fb = hand_->feedback();
  const bool hand_ok = fb.last_update_ns != 0 && !fb.stale;
  const bool arm_ok = arm_ && arm_->feedback().last_update_ns != 0 && !arm_->feedback().stale;
  const bool motion_ok = topics_->safety.latest().allow_motion;
  if (c.mode == hal::ExploreMode::kStop) {
    status_.command_id = c.id;
    if (is_executing(phase_) || is_exploring(phase_)) finish(ExploreOutcome::kStopped, ExploreReason::kNone);
    enter(ExplorePhase::kIdle, tick);
    return;
  }
  if (!hand_ok || !arm_ok || !motion_ok) return reject(c.id, ExploreReason::kHandNotReady);

  switch (c.mode) {
    case hal::ExploreMode::kStart: {
      ExplorationBox box;
      box.centre_m = to_vec3(c.box.pose.position_m);
      const auto& q = c.box.pose.orientation_wxyz;
      box.orientation = Quat(q[0], q[1], q[2], q[3]);
      box.size_m = to_vec3(c.box.size_m);
      // Edge signs first: the field's check names non-finite and orientation problems the same way.
      const FieldInitResult r = controller_.start(box);
      if (r.status != Status::kOk) {
        field_started_ = false;
        if (is_exploring(phase_)) enter(ExplorePhase::kIdle, tick);
        return reject(c.id, to_reason(r.reason));
      }
      const Mat3 R = box.orientation.normalized().toRotationMatrix();
      double bottom = 1e9;
      for (int i = 0; i < 8; ++i) {
        const Vec3 s((i & 1) ? 0.5 : -0.5, (i & 2) ? 0.5 : -0.5, (i & 4) ? 0.5 : -0.5);
        bottom = std::fmin(bottom, (box.centre_m + R * s.cwiseProduct(box.size_m)).z());
      }
      controller_.field().set_floors(bottom + params_.tcp_floor_height_m,
                                     bottom + params_.tip_floor_height_m);
      field_started_ = true;
      const PotentialField& f = controller_.field();
      small_base_ = f.observer().small_count();
      large_base_ = f.observer().large_count();
      contacts_base_ = f.counters().contacts_inserted.value();
      HandJointVec q0;  // the hand shape the execution's reshape stage returns to
      for (std::size_t j = 0; j < hal::kHandJoints; ++j)
        q0(static_cast<Eigen::Index>(j)) = fb.position_rad[j];
      execution_.set_start_shape(q0);
      status_.command_id = c.id;
      finish(ExploreOutcome::kNone, ExploreReason::kNone);
      enter(ExplorePhase::kExploring, tick);
      return;
    }
    case hal::ExploreMode::kAttractors: {
      if (!field_started_) return reject(c.id, ExploreReason::kNoFieldStarted);
      std::array<Vec3, hal::kMaxAttractors> pts = zero_array<Vec3, hal::kMaxAttractors>();
      const std::size_t n = c.count <= hal::kMaxAttractors ? c.count : hal::kMaxAttractors;
      for (std::size_t i = 0; i < n; ++i) pts[i] = to_vec3(c.attractors_m[i]);
      (void)controller_.set_host_attractors(pts.data(), n);
      // New attractors restart a field that ran out of them.
      if (phase_ == ExplorePhase::kExhausted || !is_exploring(phase_)) {
        (void)controller_.field().start();
        enter(ExplorePhase::kExploring, tick);
      }
      status_.command_id = c.id;
      status_dirty_ = true;
      return;
    }
    case hal::ExploreMode::kExecute: {
      std::array<Vec3, kRcpCount> x;
      Mat4 palm;
      if (have_out_) {
        x = out_.rcp_position_m;
        palm = out_.palm;
      } else {
        RcpKinematics k;
        PotentialFieldControllerInputs in;
        in.arm_q = to_joint_vec(arm_->feedback().position_rad);
        for (std::size_t j = 0; j < hal::kHandJoints; ++j)
          in.hand_q(static_cast<Eigen::Index>(j)) = fb.position_rad[j];
        controller_.vmc().kinematics(in.arm_q, in.hand_q, &k);
        x = k.position;
        palm = k.palm;
      }
      const ExploreReason r = execution_.start(c.affordance, palm, x);
      if (r != ExploreReason::kNone) return reject(c.id, r);
      status_.command_id = c.id;
      status_.lift_height_m = 0.0;
      finish(ExploreOutcome::kNone, ExploreReason::kNone);
      disturbed_link_ = 0;
      enter(ExplorePhase::kApproach, tick);
      return;
    }
    default:
      return;
  }
}

void HandModule::stop_outputs(const Tick& tick, bool feedback_ok) {
  (void)hand_->set_torques(hal::HandJoints{});
  controller_.reset_pd();
  have_out_ = false;
  touch_ticks_ = {};
  miss_ticks_ = {};
  if (is_exploring(phase_) || is_executing(phase_)) {
    finish(ExploreOutcome::kFailed, feedback_ok ? ExploreReason::kSafetyStop : ExploreReason::kHandNotReady);
    enter(ExplorePhase::kIdle, tick);
  }
}

void HandModule::control(const Tick& tick, const PotentialFieldControllerInputs& in) {
  ControllerStepOptions o;
  o.arm_locked = !params_.arm_enabled;
  // RCP positions of the last tick (one hand period old); FK now on the first tick.
  std::array<Vec3, kRcpCount> x;
  Mat4 palm;
  if (have_out_) {
    x = out_.rcp_position_m;
    palm = out_.palm;
  } else {
    RcpKinematics k;
    controller_.vmc().kinematics(in.arm_q, in.hand_q, &k);
    x = k.position;
    palm = k.palm;
  }
  for (bool& b : o.override_velocity) b = true;
  const double elapsed = to_seconds(tick.now_ns - phase_start_ns_);

  switch (phase_) {
    case ExplorePhase::kIdle:
      o.run_field = false;
      break;
    case ExplorePhase::kExploring:
    case ExplorePhase::kSmallReconfiguration:
    case ExplorePhase::kLargeReconfiguration:
    case ExplorePhase::kExhausted: {
      o.run_field = true;
      for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) o.override_velocity[f] = false;
      o.override_velocity[kRcpTcp] = false;  // the TCP follows the field (floors, follow: see configure)
      break;
    }
    case ExplorePhase::kApproach:
    case ExplorePhase::kClose:
    case ExplorePhase::kLift:
    case ExplorePhase::kHold: {
      std::array<bool, kHandFingers> touching{};
      for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) touching[f] = in_contact(f);
      const ExecutionTransition t = execution_.step(phase_, tick.now_ns, elapsed, palm, x, in, touching,
                                                    have_out_ ? &out_ : nullptr, o);
      if (phase_ == ExplorePhase::kLift || phase_ == ExplorePhase::kHold) {
        status_.lift_height_m = execution_.lift_height_m();
      }
      if (t.finish) finish(t.outcome, t.reason);
      if (t.change_phase) enter(t.phase, tick);
      break;
    }
  }

  out_ = controller_.step(tick, in, o);
  have_out_ = true;
  if (out_.status != Status::kOk) {
    (void)hand_->set_torques(hal::HandJoints{});
    if (is_exploring(phase_) || is_executing(phase_)) {
      finish(ExploreOutcome::kFailed, ExploreReason::kInvalidInput);
      enter(ExplorePhase::kIdle, tick);
    }
    return;
  }
  if (o.run_field && is_exploring(phase_)) {
    const ExplorePhase p = to_phase(out_.field.mode);
    if (p != phase_) {
      status_dirty_ = true;
      phase_ = p;
    }
  }
  hal::HandJoints tau{};
  const bool gripping = is_executing(phase_);  // the execution's grip feed-forward, within the torque limit
  const double limit = controller_.vmc().config().torque_limit_nm;
  for (std::size_t j = 0; j < hal::kHandJoints; ++j) {
    const auto i = static_cast<Eigen::Index>(j);
    const double t = out_.hand_torque_nm(i) + (gripping ? execution_.grip_torque_nm()(i) : 0.0);
    tau[j] = std::fmin(std::fmax(t, -limit), limit);
  }
  (void)hand_->set_torques(tau);
  if (arm_ && params_.arm_enabled && phase_ != ExplorePhase::kIdle) {
    JointVec qd = out_.arm_qdot;
    if (is_exploring(phase_)) {
      // Anti wind-up: the trajectory integrates the stream into its own target. A blocked arm (hand resting
      // on the object or the table) let that target run ahead of the measured joints, and the arm's stiff
      // servo pressed the hand with the lead (ft-collision at 60-120 N). Pull the target back to the measured
      // joints: a blocked arm then leads by |qdot| / gain only.
      const TrajectoryOutput& tr = topics_->trajectory.latest();
      if (tr.valid && tr.phase == TrajectoryPhase::kStreaming) {
        qd += params_.arm_windup_gain_per_s * (in.arm_q - tr.q_target);
      }
    }
    topics_->arm_stream.publish(ArmStream{true, qd, tick.now_ns}, tick.now_ns);
  }
}

void HandModule::queue_contact(const hal::Contact& c) {
  if (queue_count_ == kStreamQueue) {  // full: drop the oldest
    queue_head_ = (queue_head_ + 1) % kStreamQueue;
    --queue_count_;
    ++contacts_dropped_;
  }
  queue_[(queue_head_ + queue_count_) % kStreamQueue] = c;
  ++queue_count_;
}

void HandModule::flush(const Tick& tick) {
  if (queue_count_ == 0) return;
  const TimeNs oldest = queue_[queue_head_].time_ns;
  const bool full = queue_count_ >= hal::kMaxContactsPerBatch;
  if (!full && tick.now_ns - oldest < batch_period_ns_) return;
  if (!host_) {  // nowhere to send: everything pending is dropped
    contacts_dropped_ += static_cast<std::uint32_t>(queue_count_);
    queue_count_ = 0;
    return;
  }
  hal::ContactStream batch{};
  const std::size_t n = queue_count_ < hal::kMaxContactsPerBatch ? queue_count_ : hal::kMaxContactsPerBatch;
  for (std::size_t i = 0; i < n; ++i) batch.contacts[i] = queue_[(queue_head_ + i) % kStreamQueue];
  batch.count = static_cast<std::uint8_t>(n);
  if (host_->send(batch) == Status::kOk) {
    queue_head_ = (queue_head_ + n) % kStreamQueue;
    queue_count_ -= n;
    ++batches_sent_;
    contacts_sent_ += static_cast<std::uint32_t>(n);
  } else {
    ++stream_refusals_;  // stays queued; retried next tick
  }
}

void HandModule::stream_contacts(const Tick& tick) {
  const hal::HandFeedback& fb = hand_->feedback();
  for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
    const ContactEstimate& ce = out_.contacts[f];
    // Contact state with hysteresis: on after contact_debounce_ticks touching samples, off after as many
    // without (the pad's force noise near the threshold must not flicker a grasp into "lost").
    if (ce.valid) {
      miss_ticks_[f] = 0;
      if (touch_ticks_[f] < params_.contact_debounce_ticks) ++touch_ticks_[f];
    } else if (++miss_ticks_[f] >= kReleaseFactor * params_.contact_debounce_ticks) {
      touch_ticks_[f] = 0;
    }
    const hal::TactilePad& pad = fb.tactile[f];
    if (!ce.valid || pad.last_update_ns == seen_[f]) continue;
    seen_[f] = pad.last_update_ns;
    if (have_streamed_[f] && (ce.point_m - last_streamed_[f]).norm() < params_.stream_spacing_m) {
      ++contacts_merged_;
      continue;
    }
    have_streamed_[f] = true;
    last_streamed_[f] = ce.point_m;
    hal::Contact c;
    c.position_m = {ce.point_m.x(), ce.point_m.y(), ce.point_m.z()};
    c.normal = {ce.normal.x(), ce.normal.y(), ce.normal.z()};
    c.normal_force_n = ce.normal_force_n;
    c.fingertip = static_cast<std::uint8_t>(f);
    c.time_ns = pad.last_update_ns;
    queue_contact(c);
  }
  flush(tick);
}

void HandModule::send_status(const Tick& tick) {
  const PotentialField& f = controller_.field();
  status_.time_ns = tick.now_ns;
  status_.phase = phase_;
  if (field_started_) {
    status_.contacts = f.counters().contacts_inserted.value() - contacts_base_;
    status_.small_reconfigurations = static_cast<std::uint16_t>(f.observer().small_count() - small_base_);
    status_.large_reconfigurations = static_cast<std::uint16_t>(f.observer().large_count() - large_base_);
  }
  status_.attractors =
      static_cast<std::uint16_t>(f.attractor_count() < 0xFFFF ? f.attractor_count() : 0xFFFF);
  std::uint8_t mask = 0;
  for (std::size_t k = 0; k < static_cast<std::size_t>(kHandFingers); ++k) {
    if (in_contact(k)) mask = static_cast<std::uint8_t>(mask | (1u << k));
  }
  status_.fingers_in_contact = mask;
  status_.contacts_sent = contacts_sent_;
  status_.contacts_dropped = contacts_dropped_;
  if (!host_) return;
  if (!status_dirty_ && tick.now_ns - last_status_ns_ < status_period_ns_) return;
  if (host_->send(status_) == Status::kOk) {
    status_dirty_ = false;
    last_status_ns_ = tick.now_ns;
  }
}

void HandModule::run(const Tick& tick) {
  ResetRequest r;
  if (reset_sub_.update(r)) {
    if (is_exploring(phase_) || is_executing(phase_)) finish(ExploreOutcome::kStopped, ExploreReason::kNone);
    enter(ExplorePhase::kIdle, tick);
  }
  hal::ExploreCommand cmd;
  if (explore_sub_.update(cmd)) handle(cmd, tick);

  const hal::HandFeedback& fb = hand_->feedback();
  const bool hand_ok = fb.last_update_ns != 0 && !fb.stale;
  const bool arm_ok = arm_ && arm_->feedback().last_update_ns != 0 && !arm_->feedback().stale;
  const bool motion_ok = topics_->safety.latest().allow_motion;
  watch_links(hand_ok, arm_ok);
  if (!hand_ok || !arm_ok || !motion_ok) {
    stop_outputs(tick, hand_ok && arm_ok);
  } else {
    PotentialFieldControllerInputs in;
    in.arm_q = to_joint_vec(arm_->feedback().position_rad);
    for (std::size_t j = 0; j < hal::kHandJoints; ++j) {
      const auto i = static_cast<Eigen::Index>(j);
      in.hand_q(i) = fb.position_rad[j];
      in.hand_qdot(i) = fb.velocity_rad_s[j];
    }
    for (std::size_t f = 0; f < static_cast<std::size_t>(kHandFingers); ++f) {
      const hal::TactilePad& pad = fb.tactile[f];
      FingertipTactile& t = in.tactile[f];
      t.usable = !pad.stale && !pad.fault;
      t.contact = pad.contact;
      t.u_m = pad.location_m[0];
      t.v_m = pad.location_m[1];
      t.normal_force_n = pad.normal_force_n;
    }
    control(tick, in);
    stream_contacts(tick);
  }
  send_status(tick);
  if (end_pending_) {
    topics_->execution_end.publish(execution_end_, tick.now_ns);
    end_pending_ = false;
  }
}

}  // namespace gk::fw
