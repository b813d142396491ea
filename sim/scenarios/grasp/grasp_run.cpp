#include "sim/scenarios/grasp/grasp_run.hpp"

#include "sim/session/run_report.hpp"
#include "support/alloc_counter/alloc_counter.hpp"

namespace gk::sim {
namespace {

using json = nlohmann::json;

json pose_json(const hal::Pose& p) {
  return {{"xyz", p.position_m}, {"wxyz", p.orientation_wxyz}};
}

}  // namespace

GraspRun::GraspRun(const Scenario& scenario, const FaultPlan& faults, const GraspRunOptions& options)
    : faults_(faults), options_(options) {
  HilOptions opt;
  opt.params = options_.params;
  opt.corruptions = faults_.corruptions;
  opt.sim.seed = options_.seed;
  opt.sim.log_dir = options_.log_dir;
  opt.duration_s = options_.duration_s;
  opt.grasp = options_.grasp;
  opt.hooks = &allocations_;
  session_ = std::make_unique<HilSession>(scenario, opt);
  vision_ = attach_vision(*session_, faults_.vision);
  servo_ = attach_servo_report(*session_);
  session_->firmware().set_time_source(&clock_);
}

GraspRun::~GraspRun() {
  // The host tasks detach from the session before it goes.
  servo_.reset();
  vision_.reset();
  if (session_) session_->firmware().set_time_source(nullptr);
}

HilResult GraspRun::run(const std::function<void(const HilSession&)>& progress, double progress_s) {
  return session_->run(progress, progress_s);
}

json GraspRun::report(const HilResult& r) const {
  const HilSession& s = *session_;
  const Scenario& scenario = s.scenario();
  RunReport common = run_report_of(s, r);
  common.scenario_file = scenario.source;
  common.fault_specs = RunFaultSpecs{options_.injected_faults, faults_.reserved, r.corrupted_frames};
  common.allocations = RunAllocations{allocations_.allocations(),
                                      std::string(counting_method()) + ", armed around every Firmware::tick"};
  json j;
  write_run_report(common, j);

  // The authenticated host link as both ends count it (docs/can-protocol.md, host link security).
  const auto& host = s.host();
  const hal::HostLinkAuth fw_auth = s.firmware().host_endpoint().auth();
  j["host_link"] = {{"session", fw_auth.session},
                    {"host_counter", fw_auth.host_counter},
                    {"firmware_rejected",
                     {{"bad_mac", fw_auth.bad_mac},
                      {"stale_counter", fw_auth.stale_counter},
                      {"wrong_session", fw_auth.wrong_session}}},
                    {"heartbeats_sent", host.counters().heartbeats_sent},
                    {"commands_sent", host.counters().commands_sent},
                    {"host_rejected",
                     {{"bad_mac", host.counters().bad_mac},
                      {"stale_counter", host.counters().stale_counter},
                      {"wrong_session", host.counters().wrong_session}}}};
  j["lift_height_m"] = r.lift_height_m;
  j["final_rise_m"] = r.final_rise_m;
  j["reported_lift_height_m"] = r.reported_lift_height_m;
  const auto& cost = s.firmware().executive().tick_cost();
  j["tick_cost_us"] = {{"p50", static_cast<double>(cost.percentile_ns(0.5)) * 1e-3},
                       {"p99", static_cast<double>(cost.percentile_ns(0.99)) * 1e-3},
                       {"max", static_cast<double>(cost.max_ns()) * 1e-3},
                       {"mean", static_cast<double>(cost.mean_ns()) * 1e-3}};
  if (scenario.grasp.present) {
    const hal::GraspCommand& c = s.grasp_command();
    j["grasp"] = {{"sent_s", r.grasp_sent_s},
                  {"attempts", r.attempts},
                  {"resets", r.resets},
                  {"outcome_time_s", r.outcome_time_s},
                  {"command",
                   {{"pre_grasp", pose_json(c.pre_grasp)},
                    {"grasp", pose_json(c.grasp)},
                    {"approach", c.approach},
                    {"opening_m", c.opening_m},
                    {"force_limit_n", c.force_limit_n}}}};
  }
  if (vision_) j["vision"] = vision_->to_json(true);
  j["servo_enabled"] = options_.params.servo.enabled;
  if (servo_) servo_->write(j);
  return j;
}

}  // namespace gk::sim
