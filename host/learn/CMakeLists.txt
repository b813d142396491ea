# gk_host_learn: learned grasp ranking. The features of a box-face hypothesis (the same from a trial record
# and from a planner hypothesis), examples from trial files, and the ranking metrics.
# gk_host_learn_model: the networks (libtorch, in one translation unit): training, inference, model files.
gk_library(gk_host_learn
  SOURCES grasp_features.cpp grasp_examples.cpp ranking_metrics.cpp
  PUBLIC_DEPS gk_host_dataset gk_host_decomposition gk_host_grasp)
find_package(Torch REQUIRED)
gk_library(gk_host_learn_model
  SOURCES grasp_model.cpp
  PUBLIC_DEPS gk_host_learn
  DEPS ${TORCH_LIBRARIES})
