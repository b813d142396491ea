# sim/scenarios/explore: object surface, flow action -> ExploreCommand, the exploration JSON report and PNG (kinematic
# runs of the explore scenarios; the firmware-in-the-loop run is tests/hil/explore_host).
if(TARGET gk_sim_explore)
  gk_test(test_tool_explore SOURCES test_explore_report.cpp DEPS gk_sim_explore LABELS tools TIMEOUT 120)
  target_compile_definitions(test_tool_explore PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
