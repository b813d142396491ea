# tests/support: the allocation guard counts every allocation form and keeps new/delete pairs intact
# (run under the asan and tsan presets too, where the guard counts through the sanitizer's hook).
gk_test(test_alloc_guard SOURCES test_alloc_guard.cpp DEPS gk_test_support LABELS threads)
