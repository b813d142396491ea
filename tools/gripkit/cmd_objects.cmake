# gripkit objects: the object set (gk_sim_trials) and its contact sheet (object_sheet.cpp, OpenCV).
target_sources(gripkit PRIVATE ${CMAKE_CURRENT_LIST_DIR}/object_sheet.cpp)
target_link_libraries(gripkit PRIVATE gk_sim_trials gk_opencv)
