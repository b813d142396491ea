# bench_object_cost: plant cost of one resting object, analytic shapes and a mesh at several face budgets.
add_executable(bench_object_cost ${CMAKE_CURRENT_LIST_DIR}/bench_object_cost.cpp)
target_link_libraries(bench_object_cost PRIVATE gk_sim_trials gk_sim_plant)
target_include_directories(bench_object_cost PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(bench_object_cost PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gk_warnings(bench_object_cost)
