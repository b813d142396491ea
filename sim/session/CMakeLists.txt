# gk_sim_session: the lockstep session framework shared by every scenario (sim/scenarios/*): the fault
# plan of every fault kind.
gk_library(gk_sim_session
  SOURCES vision_faults.cpp fault_plan.cpp
  PUBLIC_DEPS gk_sim_lockstep)
