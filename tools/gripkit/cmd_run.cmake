# gripkit run: the grasp run (gk_sim_grasp: lockstep HIL with faults, allocation guard, vision and servo
# figures, its report), firmware parameter files and the fault plan of the command line.
target_link_libraries(gripkit PRIVATE gk_sim_grasp gk_sim_lockstep gk_fw_runtime gk_fw_config gk_sim_session)
