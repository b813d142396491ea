gk_test(test_sim_plant_mesh SOURCES test_surface_mesh.cpp test_mesh_file_counts.cpp DEPS gk_sim_plant)
gk_test(test_sim_plant SOURCES test_plant.cpp DEPS gk_sim_plant TIMEOUT 120)
target_compile_definitions(test_sim_plant PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gk_test(test_sim_plant_ellipsoid SOURCES test_ellipsoid_contact.cpp DEPS gk_sim_plant)
