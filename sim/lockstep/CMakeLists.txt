# sim/lockstep: the deterministic one-process harness (virtual time, in-process or external buses,
# scenario loader; the host side of the link is host/link). Scenario names resolve in the config directory's
# scenarios/ (hal/platform/data_dir.hpp) unless $GRIPKIT_SCENARIO_DIR says otherwise.
find_package(nlohmann_json 3 REQUIRED)
gk_library(gk_sim_lockstep
  SOURCES scenario.cpp bus_log.cpp external_bus.cpp simulator.cpp firmware_in_loop.cpp grasp_script.cpp hil_session.cpp
  PUBLIC_DEPS gk_host_link gk_sim_devices gk_sim_plant gk_backend_inproc gk_hal_protocol gk_fw_runtime
    nlohmann_json::nlohmann_json
  DEPS gk_backends gk_hal_platform)
# The fault-spec grammar shared by every fault parser; the host bring-up shared by every host task; the
# ground-truth probes every session samples.
target_sources(gk_sim_lockstep PRIVATE fault_spec.cpp bring_up.cpp ground_truth.cpp)
