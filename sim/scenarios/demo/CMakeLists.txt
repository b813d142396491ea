# gk_sim_demo: one object of the main demo (sensor view -> plan -> GraspCommand over the host link ->
# firmware + plant in lockstep), used by gripkit demo and tests/hil/demo.
find_package(nlohmann_json 3 REQUIRED)
gk_library(gk_sim_demo
  SOURCES demo_session.cpp
  PUBLIC_DEPS gk_host_pipeline gk_sim_session gk_sim_lockstep gk_fw_runtime nlohmann_json::nlohmann_json)
