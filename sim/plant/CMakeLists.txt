# sim/plant: the Simbody plant (arm, F/T sensor, gripper or hand, table, objects). Knows nothing of CAN:
# it may include hal/base only. Simbody stays inside this target (pimpl); users see Eigen types.
find_package(Simbody REQUIRED CONFIG)
find_package(assimp REQUIRED CONFIG)

# The translation units that include Simbody.h. Keep them few: the headers are heavy.
set(GK_PLANT_SIMBODY_SOURCES plant.cpp plant_build.cpp plant_forces.cpp)
gk_library(gk_sim_plant
  SOURCES surface_mesh.cpp mesh_file.cpp objects.cpp ellipsoid_nearest.cpp ${GK_PLANT_SIMBODY_SOURCES}
  DEPS SimTKsimbody SimTKmath SimTKcommon assimp::assimp
  PUBLIC_DEPS gk_hal_base Eigen3::Eigen)
# Simbody 3.7's headers do not compile as C++20 (ambiguous reversed operator== on its index types), and
# Debian builds libsimbody without NDEBUG: its State classes have debug-only members, so code including
# Simbody.h must not define NDEBUG either (a Release -DNDEBUG TU crashes in StateImpl).
set_source_files_properties(${GK_PLANT_SIMBODY_SOURCES} PROPERTIES COMPILE_OPTIONS "-std=c++17;-UNDEBUG")
