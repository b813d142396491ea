# cmake --install into a temporary prefix, a consumer project built against it (consumer/), and the installed
# gripkit run from outside the source tree (install_test.py). Needs the whole build (what gets installed).
add_test(NAME install.prefix
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/install_test.py ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
          ${PROJECT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/../shared/data/bunny.ply)
set_tests_properties(install.prefix PROPERTIES LABELS "install" TIMEOUT 600)
