# `gripkit learn` and `gripkit plan --ranker` from outside: the command line (help, bad input, progress,
# outputs) and python3-torch opening a model file and recomputing gripkit's scores from the documented
# layout. Trial files come from trial_fixture (tests/interop/dataset).
if(TARGET gripkit AND TARGET trial_fixture)
  add_test(NAME cli.learn
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli_learn.py $<TARGET_FILE:gripkit>
            $<TARGET_FILE:trial_fixture>)
  set_tests_properties(cli.learn PROPERTIES TIMEOUT 300 LABELS "interop;cli")
endif()
# tools/bench/bench_learning (docs/learning-results.md) on one named and one procedural object, a few trials
# each, into a fresh folder of the build tree.
if(TARGET gripkit)
  set(work ${CMAKE_CURRENT_BINARY_DIR}/learning-smoke)
  add_test(NAME bench.learning_smoke_clean COMMAND ${CMAKE_COMMAND} -E rm -rf ${work})
  set_tests_properties(bench.learning_smoke_clean PROPERTIES FIXTURES_SETUP learning_smoke_work LABELS "interop;bench")
  add_test(NAME bench.learning_smoke
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/bench/bench_learning --gripkit $<TARGET_FILE:gripkit>
            --named ${PROJECT_SOURCE_DIR}/config/objects/zwieback.json --procedural 1 --trials 6 --jobs 1 --epochs 2
            --work ${work} --md ${work}/learning-results.md --figures ${work}/figures --model-out ${work}/kept.pt)
  set_tests_properties(bench.learning_smoke PROPERTIES TIMEOUT 300 LABELS "interop;bench"
                       FIXTURES_REQUIRED learning_smoke_work PASS_REGULAR_EXPRESSION "bench_learning: wrote")
endif()
