# gripkit run --servo: which firmware servo setting a camera scenario runs with (auto / on / off, explicit --config).
if(TARGET gk_sim_servo)
  gk_test(test_servo_mode SOURCES test_servo_mode.cpp DEPS gk_sim_servo LABELS tools)
endif()
