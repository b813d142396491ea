# gk_sim_explore: tactile exploration in the lockstep loop: ExploreHostTask (host::ExploreFlow over the host
# link), the run session (firmware in the loop, or the kinematic explorer), the object surface for ground
# truth, the JSON report and the PNG plot.
find_package(nlohmann_json 3 REQUIRED)
gk_library(gk_sim_explore
  SOURCES object_surface.cpp explore_task.cpp explore_session.cpp explore_report.cpp explore_plot.cpp
  PUBLIC_DEPS gk_host_tactile gk_sim_session gk_sim_lockstep gk_fw_runtime nlohmann_json::nlohmann_json
  DEPS gk_opencv)
