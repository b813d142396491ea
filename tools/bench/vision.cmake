# bench_vision: vision tracker cost per stereo pair (median, p90) and hand-pose accuracy against the plant on
# rendered frames of servo-calib-error, the tracked-frame PNG; --seeds N tabulates gripkit run over seeds
# (open-loop vs servoed error, convergence) with an error-vs-time PNG.
# gk_sim_vision is sim/scenarios/vision.
if(TARGET gk_host_vision AND TARGET gk_sim_lockstep)
  add_executable(bench_vision ${CMAKE_CURRENT_LIST_DIR}/bench_vision.cpp)
  target_link_libraries(bench_vision PRIVATE gk_sim_vision CLI11::CLI11 nlohmann_json::nlohmann_json)
  gk_warnings(bench_vision)
endif()
