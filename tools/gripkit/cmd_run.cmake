# gripkit run: lockstep HIL (firmware in the loop, host-link client, Simbody plant), firmware parameter files,
# and the allocation guard counting heap use inside every firmware tick.
target_link_libraries(gripkit PRIVATE gk_sim_lockstep gk_fw_runtime gk_fw_config gk_test_support)
