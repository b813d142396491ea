# Dataset files from outside gripkit (h5py) and the `gripkit dataset` command line. trial_fixture writes
# trial files of sample records.
find_package(CLI11 CONFIG REQUIRED)
add_executable(trial_fixture trial_fixture.cpp)
target_link_libraries(trial_fixture PRIVATE gk_host_dataset CLI11::CLI11)
gk_warnings(trial_fixture)
add_dependencies(gk_tests_interop trial_fixture)

# h5py (the Debian python3-h5py) reads a file written by gripkit: fields, shapes, types, attributes.
add_test(NAME interop.dataset.h5py
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_h5py.py $<TARGET_FILE:trial_fixture>)
set_tests_properties(interop.dataset.h5py PROPERTIES TIMEOUT 60 LABELS "interop;dataset")

if(TARGET gripkit)
  add_test(NAME cli.dataset
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_dataset.py $<TARGET_FILE:gripkit>
            $<TARGET_FILE:trial_fixture>)
  set_tests_properties(cli.dataset PROPERTIES TIMEOUT 120 LABELS "interop;dataset;cli")
endif()
