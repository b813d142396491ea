gk_fuzz(fuzz_object SOURCES fuzz_object.cpp DEPS gk_sim_trials)
