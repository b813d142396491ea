#pragma once
// Module of the hand: tactile exploration by the dynamic potential field and execution of a grasp
// affordance (DESIGN 5 "Potential-field finger control", 8E; docs/tactile-exploration.md).
//
// Every hand tick (333 Hz, before the hand driver):
//   inputs   hand joints + tactile pads (hal::Hand), arm joints (hal::Arm, for the arm FK), the latest
//            ExploreCommand (Topics::explore), host Reset (Topics::reset, stops), the safety verdict.
//   control  PotentialFieldController (firmware/control/vmc.hpp): FK -> field -> VMC (stacked Jacobians,
//            DLS) -> hand joint PD. Hand torques go to the Allegro driver; the arm part of the solution
//            is streamed as joint velocities on Topics::arm_stream (explore.arm_enabled; otherwise the arm
//            is locked out of the solve and stays still).
//   contacts each new tactile sample with contact (force >= explore.min_contact_force_n) becomes a
//            Contact in the BASE frame: point on the fingertip surface from the pad (u, v) and the
//            fingertip pose (hand FK on the arm FK), normal from the fingertip orientation, fingertip id,
//            the sample's time. Contacts are streamed in ContactStream batches.
//   contact  a fingertip is in contact after contact_debounce_ticks touching samples and out of it after
//            4 x contact_debounce_ticks without (hysteresis against pad noise near the force threshold).
//   status   ExploreStatus every explore.status_period_ms and on every change of phase/outcome/reason.
//
// Modes (ExploreCommand::mode):
//   kStart       the box is checked (empty, inverted, outside explore.workspace_* -> rejected with the
//                reason); the field is laid over it. The TCP and the fingertips follow the field (field
//                descent, contact insertion, consumption, tangential motion in contact, small and large
//                reconfigurations); the TCP also follows the fingertips' mean velocity and stays above a
//                floor (explore.tcp_floor_height_m over the box bottom; tips above
//                explore.tip_floor_height_m); TCP gain explore.tcp_field_gain, follow explore.tcp_follow. The
//                reconfiguration home is the configuration at the Start. The streamed arm velocity also pulls
//                the trajectory's integrated target back to the measured joints
//                (explore.arm_windup_gain_per_s): a blocked arm never presses the hand with a lead.
//   kAttractors  replace the host attractors (needs a started field, else rejected kNoFieldStarted).
//   kExecute     the affordance is checked and executed by AffordanceExecution (the hand shape at the
//                last accepted kStart is its reshape goal)
//                (firmware/runtime/affordance_execution.hpp): approach, close, lift, hold; outcome kHeld,
//                kLost or kFailed with the step's reason.
//   kStop        back to idle: zero RCP velocities, the PD holds the last reference.
// A host Reset or a safety stop ends any activity (outcome kStopped / kFailed with kSafetyStop).
// Not ready (hand or arm feedback stale or absent): zero torque, no stream, commands rejected
// kHandNotReady; an activity it interrupts ends kFailed with kHandNotReady.
// Link watch: during an execution, a gap of more than 2.5 periods between complete feedback sets of the
// arm (SYNC) or the hand (hand period), or stale feedback, marks that link disturbed; the end of every
// execution is published on Topics::execution_end with the link (the safety module reports a failure the
// disturbance explains and no fault does).
//
// Contact-stream drop policy (overflow is counted, never corrupts memory):
//   1. least informative first: a contact within explore.stream_spacing_m of the last streamed contact
//      of the same fingertip is not streamed (counted in contacts_merged());
//   2. a pending queue of kStreamQueue contacts; a batch of up to kMaxContactsPerBatch leaves when full or
//      batch_period_ms after its oldest contact; a batch the host link refuses stays queued and is retried
//      next tick. When the queue is full the OLDEST pending contact is dropped (contacts_dropped(),
//      also ExploreStatus::contacts_dropped).
//
// Ownership: the module holds the controller (~300 kB): a member of the (static) Firmware only.
// Real-time: run() is allocation-free, no clock reads, bounded (the field's step bound plus O(fingers)).

#include <array>
#include <cstdint>

#include "firmware/control/vmc.hpp"
#include "firmware/runtime/affordance_execution.hpp"
#include "firmware/runtime/feedback_gap.hpp"
#include "firmware/runtime/module.hpp"
#include "firmware/runtime/params.hpp"
#include "firmware/runtime/topic.hpp"
#include "firmware/runtime/topics.hpp"
#include "hal/api/devices/arm.hpp"
#include "hal/api/devices/hand.hpp"
#include "hal/api/devices/host_link.hpp"
#include "hal/api/devices/host_messages.hpp"

namespace gk::fw {

class HandModule final : public Module {
 public:
  static constexpr std::size_t kStreamQueue = 64;

  HandModule() = default;
  HandModule(const HandModule&) = delete;
  HandModule& operator=(const HandModule&) = delete;

  // `arm` may be null (no arm: nothing is ready). `topics` must outlive the module.
  // kInvalid when the controller refuses the parameters. Configure-time code.
  Status configure(const Params& params, hal::Hand& hand, hal::HostLink* host, hal::Arm* arm, Topics& topics);
  const char* name() const override { return "hand"; }
  void run(const Tick& tick) override;

  // Introspection (tests, tools).
  hal::ExplorePhase phase() const { return phase_; }
  const hal::ExploreStatus& status() const { return status_; }
  const PotentialFieldController& controller() const { return controller_; }
  const PotentialFieldControllerOutputs& last_output() const { return out_; }
  const AffordanceExecution& execution() const { return execution_; }
  std::uint32_t batches_sent() const { return batches_sent_; }
  std::uint32_t contacts_sent() const { return contacts_sent_; }
  std::uint32_t contacts_dropped() const { return contacts_dropped_; }
  std::uint32_t contacts_merged() const { return contacts_merged_; }
  std::uint32_t stream_refusals() const { return stream_refusals_; }

 private:
  void handle(const hal::ExploreCommand& c, const Tick& tick);
  void reject(std::uint32_t id, hal::ExploreReason reason);
  void finish(hal::ExploreOutcome outcome, hal::ExploreReason reason);
  void watch_links(bool hand_ok, bool arm_ok);
  void enter(hal::ExplorePhase p, const Tick& tick);
  void control(const Tick& tick, const PotentialFieldControllerInputs& in);
  void stream_contacts(const Tick& tick);
  void queue_contact(const hal::Contact& c);
  void flush(const Tick& tick);
  void send_status(const Tick& tick);
  void stop_outputs(const Tick& tick, bool feedback_ok);  // feedback_ok: stopped by safety, not staleness
  bool in_contact(std::size_t f) const { return touch_ticks_[f] >= params_.contact_debounce_ticks; }

  ExploreParams params_{};
  PotentialFieldController controller_{};
  hal::Hand* hand_ = nullptr;
  hal::HostLink* host_ = nullptr;
  hal::Arm* arm_ = nullptr;
  Topics* topics_ = nullptr;
  Subscription<hal::ExploreCommand> explore_sub_;
  Subscription<ResetRequest> reset_sub_;
  DurationNs batch_period_ns_ = 0;
  DurationNs status_period_ns_ = 0;

  // State.
  hal::ExplorePhase phase_ = hal::ExplorePhase::kIdle;
  hal::ExploreStatus status_{};
  bool status_dirty_ = true;
  TimeNs last_status_ns_ = 0;
  bool field_started_ = false;
  TimeNs phase_start_ns_ = 0;
  PotentialFieldControllerOutputs out_{};
  bool have_out_ = false;
  std::uint32_t small_base_ = 0;  // observer counts at the last Start
  std::uint32_t large_base_ = 0;
  std::uint32_t contacts_base_ = 0;
  std::array<std::int32_t, kHandFingers> touch_ticks_{};  // saturates at contact_debounce_ticks
  std::array<std::int32_t, kHandFingers> miss_ticks_{};

  AffordanceExecution execution_{};  // kExecute phases
  FeedbackGap arm_gap_;
  FeedbackGap hand_gap_;
  std::uint8_t disturbed_link_ = 0;  // this execution's (ExecutionEnd::disturbed_link)
  bool end_pending_ = false;         // execution_end_ waits for publication at the end of run()
  ExecutionEnd execution_end_{};

  // Contact stream.
  std::array<TimeNs, kHandFingers> seen_{};
  std::array<Vec3, kHandFingers> last_streamed_ = zero_array<Vec3, kHandFingers>();
  std::array<bool, kHandFingers> have_streamed_{};
  std::array<hal::Contact, kStreamQueue> queue_{};
  std::size_t queue_head_ = 0;  // oldest
  std::size_t queue_count_ = 0;
  std::uint32_t batches_sent_ = 0;
  std::uint32_t contacts_sent_ = 0;
  std::uint32_t contacts_dropped_ = 0;
  std::uint32_t contacts_merged_ = 0;
  std::uint32_t stream_refusals_ = 0;
};

}  // namespace gk::fw
