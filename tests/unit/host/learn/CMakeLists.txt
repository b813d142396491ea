# test_grasp_model.cpp includes libtorch itself (to write a model file of a foreign layout): the only test
# translation unit that does.
find_package(Torch REQUIRED)
gk_test(test_host_learn
  SOURCES test_grasp_features.cpp test_ranking_metrics.cpp test_grasp_model.cpp
  DEPS gk_host_learn_model ${TORCH_LIBRARIES} LABELS host)
