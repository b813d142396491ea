# gk_sim_trials: grasp trials in the simulator: the object set (object files, bare meshes, procedural
# primitives, mesh repair, rest poses) and the trial runner.
find_package(nlohmann_json 3 REQUIRED)
gk_library(gk_sim_trials
  SOURCES
    object_spec.cpp
    primitive_objects.cpp
    mesh_repair.cpp
    rest_pose.cpp
  PUBLIC_DEPS gk_sim_lockstep gk_sim_plant
  DEPS gk_hal_platform nlohmann_json::nlohmann_json)
