# A project outside gripkit that uses an installed gripkit: find_package(gripkit CONFIG) and two of its
# libraries (point-cloud I/O and synthetic shapes, box decomposition). Built by tests/install/install_test.sh.
cmake_minimum_required(VERSION 3.25)
project(gripkit_consumer LANGUAGES CXX)

find_package(gripkit CONFIG REQUIRED)
add_executable(decompose_cloud decompose_cloud.cpp)
target_link_libraries(decompose_cloud PRIVATE gripkit::gk_host_decomposition gripkit::gk_host_perception)
