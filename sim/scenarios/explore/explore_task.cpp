#include "sim/scenarios/explore/explore_task.hpp"

#include <Eigen/Geometry>

namespace gk::explore {

hal::ExploreCommand to_explore_command(const host::ExploreAction& a) {
  hal::ExploreCommand c;
  c.id = a.id;
  switch (a.kind) {
    case host::ExploreAction::Kind::kStart: {
      c.mode = hal::ExploreMode::kStart;
      const Eigen::Quaterniond q = a.box.orientation.normalized();
      c.box.pose.position_m = {a.box.centre_m.x(), a.box.centre_m.y(), a.box.centre_m.z()};
      c.box.pose.orientation_wxyz = {q.w(), q.x(), q.y(), q.z()};
      c.box.size_m = {a.box.size_m.x(), a.box.size_m.y(), a.box.size_m.z()};
      break;
    }
    case host::ExploreAction::Kind::kAttractors:
      c.mode = hal::ExploreMode::kAttractors;
      for (const Eigen::Vector3d& p : a.attractors) {
        if (c.count >= hal::kMaxAttractors) break;
        c.attractors_m[c.count++] = {p.x(), p.y(), p.z()};
      }
      break;
    case host::ExploreAction::Kind::kStop:
      c.mode = hal::ExploreMode::kStop;
      break;
    case host::ExploreAction::Kind::kExecute: {
      c.mode = hal::ExploreMode::kExecute;
      for (std::size_t f = 0; f < hal::kHandFingers && f < a.affordance.fingers.size(); ++f) {
        const auto& t = a.affordance.fingers[f];
        c.affordance.fingers[f].position_m = {t.position.x(), t.position.y(), t.position.z()};
        c.affordance.fingers[f].used = t.used;
      }
      const Eigen::Vector3d d = a.affordance.approach.normalized();
      c.affordance.approach = {d.x(), d.y(), d.z()};
      c.affordance.lift_height_m = a.lift_height_m;
      break;
    }
  }
  return c;
}

ExploreHostTask::ExploreHostTask(const ExploreTaskConfig& config, host::ExploreFlow& flow)
    : config_(config), flow_(flow), bring_up_({config.reset_fallback_s, config.reset_wait_s}) {}

void ExploreHostTask::tick(const Tick& tick, host::link::HostLinkClient& host) {
  const TimeNs now = tick.now_ns;
  if (const auto& es = host.last_explore_status()) {
    const bool changed = !last_status_ || last_status_->phase != es->phase ||
                         last_status_->outcome != es->outcome || last_status_->reason != es->reason ||
                         last_status_->command_id != es->command_id;
    if (changed) changes_.push_back({to_seconds(now), es->phase, es->outcome, es->reason, es->command_id});
    last_status_ = es;
  }
  if (!started_) {
    if (!bring_up_.tick(now, host)) return;
    start_ns_ = now;
    started_ = true;
  }

  // Contacts streamed since the last tick.
  const auto& contacts = host.contacts();
  for (; contact_cursor_ < contacts.size(); ++contact_cursor_) {
    const hal::Contact& c = contacts[contact_cursor_];
    host::TactileContact tc;
    tc.position = Eigen::Vector3d(c.position_m[0], c.position_m[1], c.position_m[2]);
    tc.normal = Eigen::Vector3d(c.normal[0], c.normal[1], c.normal[2]);
    tc.normal_force_n = c.normal_force_n;
    tc.fingertip = c.fingertip;
    tc.time_ns = c.time_ns;
    flow_.add_contact(tc);
    ++contacts_seen_;
  }

  step_ = static_cast<std::uint64_t>((now - start_ns_) / config_.control_period_ns);
  if (last_step_ && *last_step_ == step_) return;
  last_step_ = step_;
  for (const host::ExploreAction& a : flow_.step(step_)) {
    std::string error;
    if (!host.send(to_explore_command(a), &error)) {
      errors_.push_back(std::string(host::to_string(a.kind)) + ": " + error);
      continue;
    }
    sent_.push_back({a.kind, a.id, step_, to_seconds(now), a.attractors.size()});
    if (a.kind == host::ExploreAction::Kind::kStop) stopped_ns_ = now;
    if (a.kind == host::ExploreAction::Kind::kExecute) {
      executed_ns_ = now;
      executed_id_ = a.id;
    }
  }
}

}  // namespace gk::explore
