#include "sim/lockstep/grasp_script.hpp"

#include <algorithm>
#include <utility>

#include "host/link/vocabulary.hpp"

namespace gk::sim {

GraspScript::GraspScript(const GraspScriptOptions& options, std::vector<hal::GraspCommand> commands,
                         std::function<bool(hal::GraspReason)> next_on)
    : options_(options),
      commands_(std::move(commands)),
      next_on_(std::move(next_on)),
      bring_up_({options.reset_fallback_s, options.reset_wait_s}) {}

void GraspScript::tick(const Tick& tick, host::link::HostLinkClient& host) {
  const TimeNs now = tick.now_ns;
  const auto& st = host.last_status();
  if (st && (phases_.empty() || phases_.back().phase != st->phase))
    phases_.push_back({to_seconds(st->time_ns), st->phase});
  if (st) reported_lift_ = std::max(reported_lift_, static_cast<double>(st->lift_height_m));
  switch (step_) {
    case Step::kBringUp:
      if (bring_up_.tick(now, host)) {
        if (commands_.empty()) {
          step_ = Step::kIdle;
        } else {
          send(host, now, st);
        }
      }
      break;
    case Step::kWaitOutcome:
      if (st && !sent_.empty() && st->command_id == sent_.back().id && host::link::is_final(st->outcome) &&
          st->time_ns > status_time_at_send_ + ms(40)) {
        const hal::GraspReason reason = st->reason;
        sent_.back().answered = true;
        sent_.back().outcome = st->outcome;
        sent_.back().reason = st->reason;
        if (st->outcome == hal::GraspOutcome::kRejected) {
          const bool not_ready =
              reason == hal::GraspReason::kSafetyNotReady || reason == hal::GraspReason::kArmNotReady;
          if (not_ready && attempts() < static_cast<std::uint32_t>(options_.max_attempts)) {
            bring_up_.reset(host, now);
            step_ = Step::kBringUp;
            break;
          }
          if (next_on_ && next_on_(reason) && next_ + 1 < commands_.size()) {
            ++next_;
            send(host, now, st);
            break;
          }
        }
        final_ = *st;
        outcome_at_ = now;
        step_ = Step::kDone;
      }
      break;
    case Step::kIdle:
    case Step::kDone:
      break;
  }
}

void GraspScript::send(host::link::HostLinkClient& host, TimeNs now,
                       const std::optional<hal::StatusReport>& st) {
  hal::GraspCommand c = commands_[next_];
  c.id = options_.first_id + static_cast<std::uint32_t>(sent_.size());
  status_time_at_send_ = st ? st->time_ns : 0;
  host.send(c);
  sent_.push_back({c.id, next_, now});
  step_ = Step::kWaitOutcome;
}

}  // namespace gk::sim
