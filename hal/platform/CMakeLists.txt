# hal/platform: OS glue for executables (gripkit, gripkit-fw, gripkit-sim): monotonic clock, real-time
# scheduling and memory locking, the periodic thread with timing statistics, and where the data files are
# (data_dir). Not firmware code; depends on hal/base only.
find_package(Threads REQUIRED)
gk_library(gk_hal_platform SOURCES realtime.cpp periodic_thread.cpp data_dir.cpp PUBLIC_DEPS gk_hal_base Threads::Threads)
# The build-tree fallback of data_dir.cpp (used only by executables inside this build tree).
set_source_files_properties(data_dir.cpp PROPERTIES COMPILE_DEFINITIONS
  "GK_SOURCE_CONFIG_DIR=\"${PROJECT_SOURCE_DIR}/config\";GK_BUILD_TREE_DIR=\"${PROJECT_BINARY_DIR}\"")
