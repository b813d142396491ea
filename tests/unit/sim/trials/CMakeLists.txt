# The object set of grasp trials: object files and bare meshes, primitives, mesh repair, rest poses.
gk_test(test_sim_trials_objects SOURCES test_object_spec.cpp test_primitive_objects.cpp test_mesh_repair.cpp
  DEPS gk_sim_trials LABELS sim)
target_compile_definitions(test_sim_trials_objects PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gk_test(test_sim_trials_rest SOURCES test_rest_pose.cpp DEPS gk_sim_trials LABELS sim TIMEOUT 300)
target_compile_definitions(test_sim_trials_rest PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
