cmake_minimum_required(VERSION 3.25)
project(gripkit VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GK_WERROR "Treat warnings as errors on gripkit code" ON)
option(GK_BUILD_TESTS "Build tests" ON)
option(GK_BUILD_BENCHMARKS "Build benchmarks" ON)
option(GK_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(GK_FUZZ_ONLY "Configure only the HAL and the fuzz targets" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(gripkit)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Debian's python3 (with python3-can) is the interpreter for checks and interop tests.
if(EXISTS /usr/bin/python3 AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Eigen may be told at run time that heap use is forbidden (the allocation guard does so).
add_compile_definitions(EIGEN_RUNTIME_NO_MALLOC)
include(opencv)
include(params)

if(GK_BUILD_TESTS)
  enable_testing()
endif()
if(GK_BUILD_TESTS AND NOT GK_FUZZ_ONLY)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# Layering and firmware discipline are checked on every build.
add_custom_target(gk_check_layers ALL
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/check/layers.py ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Checking the layer dependency graph" VERBATIM)
add_custom_target(gk_check_firmware_rules ALL
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/check/firmware_rules.py ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Checking firmware rules (no heap, exceptions, RTTI or clock reads)" VERBATIM)
add_custom_target(gk_check_units ALL
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/tools/check/units.py ${CMAKE_CURRENT_SOURCE_DIR}
  COMMENT "Checking the unit-suffix convention" VERBATIM)

# Lower layers first. A folder is added once it has a CMakeLists.txt.
set(GK_FOLDERS
  hal/base hal/api hal/protocol hal/devices
  hal/backends/inproc hal/backends/udp hal/backends/socketcan hal/backends hal/platform
  support/alloc_counter
  firmware/control firmware/runtime
  sim/plant sim/devices sim/lockstep
  host
  sim/session sim/scenarios sim/trials
  tools
  tests)
if(GK_FUZZ_ONLY)
  # Libraries only (their fuzz targets pull in what they need), then the fuzz targets.
  list(FILTER GK_FOLDERS EXCLUDE REGEX "^(tools|tests)$")
  list(APPEND GK_FOLDERS tests/fuzz)
endif()
foreach(folder IN LISTS GK_FOLDERS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()

# cmake --install: executables, libraries with their headers and CMake package, the config directory.
include(install)
