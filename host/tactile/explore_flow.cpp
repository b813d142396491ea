#include "host/tactile/explore_flow.hpp"

namespace gk::host {

AffordanceConfig curved_affordance_config(const AffordanceConfig& base) {
  AffordanceConfig c = base;
  c.grow_angle_rad = 0.35;
  c.plane_tolerance_m = 0.006;
  return c;
}

const char* to_string(ExploreAction::Kind k) {
  switch (k) {
    case ExploreAction::Kind::kStart:
      return "start";
    case ExploreAction::Kind::kAttractors:
      return "attractors";
    case ExploreAction::Kind::kStop:
      return "stop";
    case ExploreAction::Kind::kExecute:
      return "execute";
  }
  return "?";
}

const char* to_string(ExploreFlowPhase p) {
  switch (p) {
    case ExploreFlowPhase::kIdle:
      return "idle";
    case ExploreFlowPhase::kExploring:
      return "exploring";
    case ExploreFlowPhase::kSettling:
      return "settling";
    case ExploreFlowPhase::kExecuting:
      return "executing";
    case ExploreFlowPhase::kDone:
      return "done";
  }
  return "?";
}

ExploreFlow::ExploreFlow(const ExploreFlowConfig& config)
    : config_(config), contacts_(config.contacts), supervisor_(config.supervisor) {}

void ExploreFlow::add_contacts(const hal::ContactStream& batch) {
  if (phase_ == ExploreFlowPhase::kExploring) (void)contacts_.add(batch);
}

void ExploreFlow::add_contact(const TactileContact& c) {
  if (phase_ == ExploreFlowPhase::kExploring) (void)contacts_.add(c);
}

std::vector<OrientedPoint> ExploreFlow::oriented_points() const {
  std::vector<OrientedPoint> out;
  out.reserve(contacts_.size());
  for (const auto& c : contacts_.points()) out.push_back({c.position, c.normal});
  return out;
}

const ExploreAnalysis* ExploreFlow::chosen() const {
  return analyses_.empty() ? nullptr : &analyses_[chosen_];
}

void ExploreFlow::analyse() {
  const std::vector<OrientedPoint> pts = oriented_points();
  analyses_.push_back({"default", config_.affordance, find_affordances(pts, config_.affordance)});
  if (analyses_.back().result.best() == nullptr && config_.curved_retry) {
    const AffordanceConfig curved = curved_affordance_config(config_.affordance);
    analyses_.push_back({"curved", curved, find_affordances(pts, curved)});
  }
  chosen_ = analyses_.size() - 1;
  for (std::size_t i = 0; i < analyses_.size(); ++i) {
    if (analyses_[i].result.best() != nullptr) {
      chosen_ = i;
      break;
    }
  }
}

std::vector<ExploreAction> ExploreFlow::step(std::uint64_t control_step) {
  std::vector<ExploreAction> out;
  switch (phase_) {
    case ExploreFlowPhase::kIdle: {
      ExploreAction a;
      a.kind = ExploreAction::Kind::kStart;
      a.id = next_id_++;
      a.box = config_.box;
      out.push_back(a);
      phase_ = ExploreFlowPhase::kExploring;
      for (const TactileContact& c : config_.prior_contacts) (void)contacts_.add(c);
      break;
    }
    case ExploreFlowPhase::kExploring: {
      if (control_step >= config_.steps) {
        ExploreAction a;
        a.kind = ExploreAction::Kind::kStop;
        a.id = next_id_++;
        out.push_back(a);
        analyse();
        phase_ = ExploreFlowPhase::kSettling;
        break;
      }
      if (control_step > 0 && control_step % config_.interval_steps == 0) {
        if (auto cmd = supervisor_.command_now(contacts_)) {
          ExploreAction a;
          a.kind = ExploreAction::Kind::kAttractors;
          a.id = next_id_++;
          for (std::size_t i = 0; i < cmd->count; ++i) {
            a.attractors.emplace_back(cmd->attractors_m[i][0], cmd->attractors_m[i][1],
                                      cmd->attractors_m[i][2]);
          }
          updates_.push_back({control_step, a.id, contacts_.size(), a.attractors});
          out.push_back(std::move(a));
        }
      }
      break;
    }
    case ExploreFlowPhase::kSettling: {
      if (control_step < std::uint64_t{config_.steps} + config_.settle_steps) break;
      const GraspAffordance* best = chosen() ? chosen()->result.best() : nullptr;
      if (best == nullptr) {
        phase_ = ExploreFlowPhase::kDone;
        break;
      }
      ExploreAction a;
      a.kind = ExploreAction::Kind::kExecute;
      a.id = next_id_++;
      a.affordance = *best;
      a.lift_height_m = config_.lift_height_m;
      executed_ = *best;
      out.push_back(a);
      phase_ = ExploreFlowPhase::kExecuting;
      break;
    }
    case ExploreFlowPhase::kExecuting:
    case ExploreFlowPhase::kDone:
      break;
  }
  return out;
}

}  // namespace gk::host
