#include "host/pipeline/grasp_command.hpp"

#include <algorithm>

namespace gk::host::pipeline {

hal::GraspCommand to_grasp_command(const grasp::GraspHypothesis& h, const link::CommandFrames& frames,
                                   const CommandOptions& options) {
  hal::GraspCommand c;
  c.id = options.id;
  c.pre_grasp = link::to_wire_pose(h.pregrasp, frames);
  c.grasp = link::to_wire_pose(h.grasp, frames);
  c.approach = link::to_wire_direction(h.approach, frames);
  const double wanted = std::max(h.opening_width, h.object_width + options.min_opening_margin_m);
  c.opening_m = std::min(options.stroke_m, wanted);
  c.force_limit_n = options.force_limit_n;
  c.lift_height_m = 0.0;
  c.type = hal::GraspType::kParallelJaw;
  return c;
}

}  // namespace gk::host::pipeline
