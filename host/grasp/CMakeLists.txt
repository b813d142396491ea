# gk_host_grasp: grasp hypotheses on decomposition boxes: generation, filters (task,
# visibility, occlusion, graspability, IK reachability on firmware/control's arm model), GWS scoring.
gk_library(gk_host_grasp
  SOURCES hypothesis_generation.cpp occlusion.cpp reachability.cpp grasp_scoring.cpp grasp_planner.cpp
  PUBLIC_DEPS gk_host_decomposition gk_host_quality gk_fw_control Eigen3::Eigen)
