# host/pipeline: the hypothesis -> GraspCommand convention (against the firmware's own kinematics) and the
# sensor view front end, and the decomposition of a footprint-completed view.
gk_test(test_host_pipeline
  SOURCES test_grasp_command.cpp test_sensor_view.cpp test_path_check.cpp test_view_decomposition.cpp
  DEPS gk_host_pipeline gk_host_decomposition gk_host_perception gk_fw_control LABELS host)
