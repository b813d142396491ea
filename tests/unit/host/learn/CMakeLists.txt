# test_grasp_model.cpp includes libtorch itself (to write a model file of a foreign layout): the only test
# translation unit that does.
find_package(Torch REQUIRED)
gk_test(test_host_learn
  SOURCES test_grasp_features.cpp test_ranking_metrics.cpp test_grasp_model.cpp
  DEPS gk_host_learn_model ${TORCH_LIBRARIES} LABELS host)
# CLI contract of `gripkit learn` and `gripkit plan --ranker`, and python3-torch reading a model file.
if(TARGET gripkit AND TARGET gk_trial_fixture)
  add_test(NAME cli.learn COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli_learn.py
                                  $<TARGET_FILE:gripkit> $<TARGET_FILE:gk_trial_fixture>)
  set_tests_properties(cli.learn PROPERTIES TIMEOUT 300 LABELS "host;cli")
endif()
