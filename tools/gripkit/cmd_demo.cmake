# gripkit demo: the main demo (docs/demo.md). gk_demo_session is the per-object run (sensor view -> plan ->
# GraspCommand over the host link -> firmware + plant in lockstep), shared with tests/hil/demo.
if(NOT TARGET gk_demo_session)
  add_library(gk_demo_session STATIC ${CMAKE_CURRENT_LIST_DIR}/demo_session.cpp)
  target_include_directories(gk_demo_session PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(gk_demo_session PUBLIC gk_host_pipeline gk_sim_lockstep gk_fw_runtime nlohmann_json::nlohmann_json)
  gk_warnings(gk_demo_session)
endif()
target_link_libraries(gripkit PRIVATE gk_demo_session gk_fw_config)
