# The session framework: the run report's writer.
gk_test(test_sim_run_report SOURCES test_run_report.cpp DEPS gk_sim_session LABELS sim)
