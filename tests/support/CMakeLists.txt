# gk_test_support: the test helpers on top of gk_alloc_counter (tests/support/alloc_guard.hpp).
add_library(gk_test_support INTERFACE)
target_include_directories(gk_test_support INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(gk_test_support INTERFACE gk_alloc_counter)
