#pragma once
// The JSON of an exploration run (gripkit run --scenario explore-* --json OUT, bench_explore_experiments):
//   scenario, object, mode ("firmware-in-loop" | "kinematic"), steps (budget), steps_run,
//   contacts       {count, streamed, prior (kinematic prior), received, stored, merged, evicted, invalid,
//   batch_overflow,
//                   firmware_dropped, ground_truth {checked, mean_abs_m, max_abs_m, within_5mm},
//                   points: [[x, y, z, nx, ny, nz, fingertip], ...] (base frame, m)}
//   faces          [{id, points, area_m2, centroid, normal}]   (the chosen analysis pass, largest first)
//   analysis       {pass ("default" | "curved"), passes: [{pass, faces, pairs, valid, executable}]}
//   affordances    [{thumb_face, finger_face, score, valid, executable,
//                    filters {parallelism, size, visibility, distance}, angle_deg, width_m, overlap_ratio,
//                    centre, approach, tcp_position, tcp_orientation_wxyz, fingers [{name, position, used}],
//                    fingers_used, swapped (thumb put on the upper face)}]   (every evaluated pair, best
//                    first; at most max_affordances)
//   best_affordance  index into affordances of the executed pair, or -1
//   outcome        {result, success, lift_m, held_s, hold_required_s, released, firmware {phase, outcome,
//                   reason, lift_m}, detail}
//   reconfigurations {small, large}
//   attractor_updates [{step, id, contacts, attractors: [[x, y, z], ...]}]
//   commands       [{kind, id, step, time_s, attractors}]
//   status_changes [{time_s, phase, outcome, reason, command_id}]   (firmware ExploreStatus)
//   object_pose_base {xyz, wxyz}, timing {sim_s, wall_s, real_time_factor, firmware_ticks}, faults (firmware
//   FaultReports), warnings
//   scenario_file, heap_allocations_after_configure (when ExploreRunFields has them)
// scenario, scenario_file, heap_allocations_after_configure and warnings are the run report's
// (sim/session/run_report.hpp).
// Not real-time code.

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "sim/scenarios/explore/explore_session.hpp"

namespace gk::explore {

struct ReportOptions {
  bool points = true;  // the contact points
  std::size_t max_affordances = 50;
};

// What the run adds to the report (each written when set).
struct ExploreRunFields {
  std::optional<std::string> scenario_file;
  std::optional<std::uint64_t> heap_allocations;  // heap_allocations_after_configure
};

nlohmann::json explore_json(const ExploreRunResult& r, const ReportOptions& options = {},
                            const ExploreRunFields& run = {});

}  // namespace gk::explore
