# gk_sim_servo: the visual-servo figures of a lockstep run (ground-truth open-loop and servoed errors,
# convergence time) and the servo setting a camera scenario runs with.
find_package(nlohmann_json 3 REQUIRED)
gk_library(gk_sim_servo
  SOURCES run_servo_report.cpp
  PUBLIC_DEPS gk_sim_lockstep gk_fw_runtime nlohmann_json::nlohmann_json)
