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

# tools/gripkit-dask on a dask-scheduler and two dask-workers on 127.0.0.1 (python3-distributed): shards
# merged equal the serial run. The fixture case runs trial_fixture as the workers' `dataset generate`; the
# generate case runs the real `gripkit dataset generate` (box-planner trials on the zwieback box) with the
# firmware in the loop.
if(TARGET gripkit)
  add_test(NAME interop.dataset.dask_fixture
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dask_cluster.py ${PROJECT_SOURCE_DIR}/tools/gripkit-dask
            $<TARGET_FILE:gripkit> --fixture $<TARGET_FILE:trial_fixture> -- --objects box,mug,cup --seeds 2 --per 5)
  set_tests_properties(interop.dataset.dask_fixture PROPERTIES TIMEOUT 300 LABELS "interop;dataset;dask")
  add_test(NAME interop.dataset.dask_generate
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/dask_cluster.py ${PROJECT_SOURCE_DIR}/tools/gripkit-dask
            $<TARGET_FILE:gripkit> -- --objects ${PROJECT_SOURCE_DIR}/config/objects/zwieback.json --source box
            --trials 24 --seed 2 -q)
  set_tests_properties(interop.dataset.dask_generate PROPERTIES TIMEOUT 900 LABELS "interop;dataset;dask;hil")
endif()
