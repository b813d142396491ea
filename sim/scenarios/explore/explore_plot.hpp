#pragma once
// PNG of an exploration run: top (x-y) and side (x-z) views in the base frame of the contact cloud
// (coloured by face of the chosen analysis pass, grey when in no face), the exploration box, the last
// attractor update (crosses), and the executed affordance (thumb target red, finger targets green, hollow
// when not used, TCP target and approach arrow blue); a caption line with the figures.
// Not real-time code.

#include <string>

#include "sim/scenarios/explore/explore_session.hpp"

namespace gk::explore {

// False (with `error`, one line) when the image cannot be written.
bool write_explore_png(const ExploreRunResult& r, const std::string& path, const std::string& caption,
                       std::string* error);

}  // namespace gk::explore
