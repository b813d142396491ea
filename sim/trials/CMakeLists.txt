# gk_sim_trials: grasp trials in the simulator: the object set (object files, bare meshes, procedural
# primitives, mesh repair, rest poses), the grasp sources, the trial runner with its labels and trial sets.
# Used by gripkit dataset, gripkit objects and tests/hil/trials.
find_package(nlohmann_json 3 REQUIRED)
gk_library(gk_sim_trials
  SOURCES
    object_spec.cpp
    primitive_objects.cpp
    mesh_repair.cpp
    rest_pose.cpp
    object_points.cpp
    shake_test.cpp
    contact_labels.cpp
    grasp_trial.cpp
    hand_grasp.cpp
    hand_trial.cpp
    random_grasps.cpp
    perturbed_grasps.cpp
    box_grasps.cpp
    trial_set.cpp
  PUBLIC_DEPS gk_sim_lockstep gk_sim_plant gk_host_dataset gk_host_learn gk_host_pipeline gk_host_quality gk_fw_runtime
  DEPS gk_hal_platform nlohmann_json::nlohmann_json)
