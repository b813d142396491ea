# The parser alone: object files, the scenario part parser it reuses and mesh reading, compiled into the
# target (gk_sim_trials would pull in the whole plant, whose Simbody translation units do not build with
# clang).
set(GK_FUZZ_OBJECT_SOURCES sim/trials/object_spec.cpp sim/trials/primitive_objects.cpp sim/lockstep/scenario.cpp
    sim/lockstep/fault_spec.cpp sim/plant/objects.cpp sim/plant/mesh_file.cpp sim/plant/surface_mesh.cpp)
list(TRANSFORM GK_FUZZ_OBJECT_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/)
find_package(nlohmann_json 3 REQUIRED)
find_package(assimp REQUIRED CONFIG)
gk_fuzz(fuzz_object SOURCES fuzz_object.cpp ${GK_FUZZ_OBJECT_SOURCES}
  DEPS gk_hal_platform gk_hal_protocol nlohmann_json::nlohmann_json assimp::assimp Eigen3::Eigen)
