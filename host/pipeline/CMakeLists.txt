# gk_host_pipeline: the host side of a pick, end to end: one sensor view of the scene -> object cloud ->
# box decomposition -> grasp plan -> the GraspCommand a host sends over the host link (grasp_command.hpp turns
# a host/grasp hypothesis into wire numbers through host/link), plus the pick report (JSON, PNG).
find_package(nlohmann_json 3 REQUIRED)
gk_library(gk_host_pipeline
  SOURCES grasp_command.cpp sensor_view.cpp pick_planner.cpp pick_report.cpp path_check.cpp
  PUBLIC_DEPS gk_host_link gk_host_perception gk_host_decomposition gk_host_grasp gk_fw_control gk_hal_api Eigen3::Eigen nlohmann_json::nlohmann_json)
