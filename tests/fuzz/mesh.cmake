gk_fuzz(fuzz_mesh SOURCES fuzz_mesh.cpp DEPS gk_host_perception)
