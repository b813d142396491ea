# gk_sim_session: the lockstep session framework shared by every scenario (sim/scenarios/*): the fault
# plan of every fault kind and the run report every session writes.
find_package(nlohmann_json 3 REQUIRED)
gk_library(gk_sim_session
  SOURCES vision_faults.cpp fault_plan.cpp run_report.cpp
  PUBLIC_DEPS gk_sim_lockstep nlohmann_json::nlohmann_json)
