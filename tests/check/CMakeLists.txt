# Docs, comments and help texts describe the system as it is (no external references, no run-log residue).
add_test(NAME check.docs_as_is
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/check/docs_as_is.py ${PROJECT_SOURCE_DIR})
add_test(NAME check.docs_as_is_self_test
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_docs_as_is.py ${PROJECT_SOURCE_DIR})
set_tests_properties(check.docs_as_is check.docs_as_is_self_test PROPERTIES LABELS check TIMEOUT 60)
