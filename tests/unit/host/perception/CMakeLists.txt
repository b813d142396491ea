gk_test(test_host_perception
  SOURCES test_cloud_io.cpp test_processing.cpp test_cloud_bad_input.cpp
  DEPS gk_host_perception LABELS host)
target_compile_definitions(test_host_perception PRIVATE GK_BUNNY_PLY="${PROJECT_SOURCE_DIR}/../shared/data/bunny.ply")
