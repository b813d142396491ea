# Tests mirror the tree. Each sub-folder registers its own executables with gk_test().
# Build targets that build a group of test executables only (the sanitizer stages of tools/bootstrap):
#   gk_tests_unit, gk_tests_hil, gk_tests_interop   every gk_test() under tests/unit, tests/hil, tests/interop
#   gk_tests_threads                                  the tests labelled `threads` (code that runs threads)
foreach(group unit hil interop threads)
  add_custom_target(gk_tests_${group})
endforeach()
add_subdirectory(support)
file(GLOB_RECURSE GK_TEST_LISTS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} CONFIGURE_DEPENDS */CMakeLists.txt)
list(SORT GK_TEST_LISTS)
# A CMakeLists.txt below an added folder belongs to that folder (e.g. a project its test builds).
set(GK_TEST_DIRS)
foreach(list_file IN LISTS GK_TEST_LISTS)
  get_filename_component(dir ${list_file} DIRECTORY)
  set(nested FALSE)
  foreach(added IN LISTS GK_TEST_DIRS)
    string(FIND "${dir}" "${added}/" at)
    if(at EQUAL 0)
      set(nested TRUE)
    endif()
  endforeach()
  if(NOT nested AND NOT dir STREQUAL "support" AND NOT dir STREQUAL "fuzz")
    add_subdirectory(${dir})
    list(APPEND GK_TEST_DIRS ${dir})
  endif()
endforeach()

# Layer and firmware-rule checks, also as tests (including that they catch a violation).
add_test(NAME check.layers COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check/layers.py ${PROJECT_SOURCE_DIR})
add_test(NAME check.firmware_rules
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check/firmware_rules.py ${PROJECT_SOURCE_DIR})
add_test(NAME check.self_test COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/check/test_checks.py
  ${PROJECT_SOURCE_DIR})
