# gk_sim_grasp: gripkit run's grasp run (HilSession + faults + allocation guard + vision host task + servo
# figures) and its JSON report.
find_package(nlohmann_json 3 REQUIRED)
gk_library(gk_sim_grasp
  SOURCES grasp_run.cpp
  PUBLIC_DEPS gk_sim_session gk_sim_servo gk_sim_vision gk_sim_lockstep gk_fw_runtime gk_alloc_counter
    nlohmann_json::nlohmann_json)
