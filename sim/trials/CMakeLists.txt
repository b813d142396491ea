# gk_sim_trials: grasp trials with the firmware in the loop (objects, hypothesis sources, the trial runner,
# its labels), used by gripkit dataset and tests/hil/trials.
gk_library(gk_sim_trials
  SOURCES
    shake_test.cpp
    contact_labels.cpp
    grasp_trial.cpp
    object_points.cpp
    random_grasps.cpp
    perturbed_grasps.cpp
    box_grasps.cpp
    trial_set.cpp
  PUBLIC_DEPS gk_sim_lockstep gk_host_dataset gk_host_pipeline gk_host_quality gk_fw_runtime)
