#include "sim/scenarios/explore/explore_report.hpp"

#include <cmath>

#include "host/link/host_link_client.hpp"
#include "host/link/vocabulary.hpp"
#include "sim/session/run_report.hpp"

namespace gk::explore {
namespace {

using json = nlohmann::json;

json vec(const Eigen::Vector3d& v) {
  return json::array({v.x(), v.y(), v.z()});
}

const char* finger_name(std::size_t f) {
  static const char* names[] = {"index", "middle", "ring", "thumb"};
  return f < 4 ? names[f] : "?";
}

json affordance_json(const host::GraspAffordance& a) {
  json fingers = json::array();
  for (std::size_t f = 0; f < a.fingers.size(); ++f) {
    fingers.push_back(
        {{"name", finger_name(f)}, {"position", vec(a.fingers[f].position)}, {"used", a.fingers[f].used}});
  }
  const Eigen::Quaterniond q = a.tcp_orientation.normalized();
  return {{"thumb_face", a.thumb_face},
          {"finger_face", a.finger_face},
          {"score", a.score},
          {"valid", a.valid},
          {"executable", a.executable},
          {"filters",
           {{"parallelism", a.scores.parallelism},
            {"size", a.scores.size},
            {"visibility", a.scores.visibility},
            {"distance", a.scores.distance}}},
          {"angle_deg", a.angle_rad * 180.0 / M_PI},
          {"width_m", a.width_m},
          {"overlap_m2", a.overlap_m2},
          {"overlap_ratio", a.overlap_ratio},
          {"grasp_plane_normal", vec(a.grasp_plane_normal)},
          {"centre", vec(a.centre)},
          {"approach", vec(a.approach)},
          {"tcp_position", vec(a.tcp_position)},
          {"tcp_orientation_wxyz", json::array({q.w(), q.x(), q.y(), q.z()})},
          {"fingers", fingers},
          {"fingers_used", a.fingers_used},
          {"swapped", a.swapped}};
}

bool same_pair(const host::GraspAffordance& a, const host::GraspAffordance& b) {
  return a.thumb_face == b.thumb_face && a.finger_face == b.finger_face && a.score == b.score;
}

}  // namespace

nlohmann::json explore_json(const ExploreRunResult& r, const ReportOptions& options,
                            const ExploreRunFields& run) {
  json j;
  sim::RunReport common;
  common.scenario = r.scenario;
  common.scenario_file = run.scenario_file;
  if (run.heap_allocations) common.allocations = sim::RunAllocations{*run.heap_allocations, ""};
  common.warnings = r.warnings;
  sim::write_run_report(common, j);
  j["object"] = r.object;
  j["mode"] = to_string(r.mode);
  j["steps"] = r.steps;
  j["steps_run"] = r.steps_run;
  j["step_s"] = r.step_s;

  const host::ExploreFlow& flow = *r.flow;
  const auto& cs = flow.contacts();
  const auto& cc = cs.counters();
  json contacts = {{"count", cs.size()},
                   {"streamed", r.contacts_streamed},
                   {"prior", r.prior_contacts},
                   {"received", cc.received},
                   {"stored", cc.stored},
                   {"merged", cc.merged},
                   {"evicted", cc.evicted},
                   {"invalid", cc.invalid},
                   {"batch_overflow", cc.batch_overflow},
                   {"firmware_dropped", r.contacts_dropped_fw},
                   {"ground_truth",
                    {{"checked", r.ground_truth.checked},
                     {"mean_abs_m", r.ground_truth.mean_abs_m},
                     {"max_abs_m", r.ground_truth.max_abs_m},
                     {"within_5mm", r.ground_truth.within_5mm}}}};
  json points = json::array();
  if (options.points) {
    for (const auto& c : cs.points()) {
      points.push_back({c.position.x(), c.position.y(), c.position.z(), c.normal.x(), c.normal.y(),
                        c.normal.z(), c.fingertip});
    }
  }
  contacts["points"] = points;
  j["contacts"] = contacts;

  json faces = json::array();
  json affordances = json::array();
  int best = -1;
  json passes = json::array();
  for (const host::ExploreAnalysis& a : flow.analyses()) {
    std::size_t valid = 0, executable = 0;
    for (const auto& p : a.result.pairs) {
      valid += p.valid;
      executable += p.executable;
    }
    passes.push_back({{"pass", a.pass},
                      {"faces", a.result.faces.size()},
                      {"pairs", a.result.pairs.size()},
                      {"valid", valid},
                      {"executable", executable}});
  }
  if (const host::ExploreAnalysis* a = flow.chosen()) {
    for (std::size_t i = 0; i < a->result.faces.size(); ++i) {
      const host::Face& f = a->result.faces[i];
      faces.push_back({{"id", i},
                       {"points", f.points.size()},
                       {"area_m2", f.area_m2},
                       {"centroid", vec(f.centroid)},
                       {"normal", vec(f.normal)}});
    }
    for (const host::GraspAffordance& p : a->result.pairs) {
      if (affordances.size() >= options.max_affordances) break;
      if (best < 0 && flow.executed() && same_pair(p, *flow.executed()))
        best = static_cast<int>(affordances.size());
      affordances.push_back(affordance_json(p));
    }
  }
  j["faces"] = faces;
  j["analysis"] = {{"pass", flow.chosen() ? flow.chosen()->pass : std::string("none")}, {"passes", passes}};
  j["affordances"] = affordances;
  j["best_affordance"] = best;

  const ExploreOutcomeInfo& o = r.outcome;
  j["outcome"] = {{"result", o.result},
                  {"success", o.success},
                  {"lift_m", o.lift_m},
                  {"held_s", o.held_s},
                  {"hold_required_s", o.hold_required_s},
                  {"released", o.released},
                  {"firmware",
                   {{"phase", o.firmware_phase},
                    {"outcome", o.firmware_outcome},
                    {"reason", o.firmware_reason},
                    {"lift_m", o.firmware_lift_m}}},
                  {"detail", o.detail}};
  j["reconfigurations"] = {{"small", r.small_reconfigurations}, {"large", r.large_reconfigurations}};

  json updates = json::array();
  for (const host::AttractorUpdate& u : flow.updates()) {
    json pts = json::array();
    for (const auto& p : u.attractors) pts.push_back(vec(p));
    updates.push_back({{"step", u.step}, {"id", u.id}, {"contacts", u.contacts}, {"attractors", pts}});
  }
  j["attractor_updates"] = updates;
  json cmds = json::array();
  for (const SentCommand& c : r.sent) {
    cmds.push_back({{"kind", host::to_string(c.kind)},
                    {"id", c.id},
                    {"step", c.control_step},
                    {"time_s", c.time_s},
                    {"attractors", c.attractors}});
  }
  j["commands"] = cmds;
  json changes = json::array();
  for (const ExploreStatusChange& c : r.status_changes) {
    changes.push_back({{"time_s", c.time_s},
                       {"phase", host::link::to_string(c.phase)},
                       {"outcome", host::link::to_string(c.outcome)},
                       {"reason", host::link::to_string(c.reason)},
                       {"command_id", c.command_id}});
  }
  j["status_changes"] = changes;
  const Eigen::Quaterniond q(r.object_pose_base.linear());
  j["object_pose_base"] = {{"xyz", vec(r.object_pose_base.translation())},
                           {"wxyz", json::array({q.w(), q.x(), q.y(), q.z()})}};
  j["timing"] = sim::timing_section_json(
      sim::RunTiming{r.sim_s, r.wall_s, r.real_time_factor, 0.0, 0, r.firmware_ticks});
  j["faults"] = r.faults;
  return j;
}

}  // namespace gk::explore
