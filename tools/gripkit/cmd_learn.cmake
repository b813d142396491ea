# gripkit learn: host/learn (features, examples, metrics) and its libtorch models.
target_sources(gripkit PRIVATE ${CMAKE_CURRENT_LIST_DIR}/learn_plot.cpp ${CMAKE_CURRENT_LIST_DIR}/learn_report.cpp)
target_link_libraries(gripkit PRIVATE gk_host_learn_model gk_opencv)
