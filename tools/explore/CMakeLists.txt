# gk_tool_explore: the host side of tactile exploration in the lockstep loop: ExploreHostTask
# (host::ExploreFlow over the host link), the run session (firmware in the loop, or the kinematic explorer),
# the object surface for ground truth, the JSON report and the PNG plot. Used by gripkit run
# (cmd_explore.cmake), tools/bench/explore_experiments.cmake and tests/hil/explore_host.
gk_library(gk_tool_explore
  SOURCES object_surface.cpp explore_task.cpp explore_session.cpp explore_report.cpp explore_plot.cpp run_explore.cpp
  PUBLIC_DEPS gk_host_tactile gk_sim_lockstep gk_fw_runtime nlohmann_json::nlohmann_json CLI11::CLI11
  DEPS gk_opencv)
