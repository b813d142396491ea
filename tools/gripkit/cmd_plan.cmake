# gripkit plan: box decomposition + grasp hypotheses (host/perception, host/decomposition, host/grasp, host/learn for --ranker).
target_link_libraries(gripkit PRIVATE gk_host_pipeline gk_host_grasp gk_host_decomposition gk_host_perception gk_host_learn_model)
