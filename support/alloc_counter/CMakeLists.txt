# support/alloc_counter: the heap-allocation counter (interposed malloc or the sanitizer's allocator hook) and
# AllocGuard, used by gripkit run, the benchmarks and the tests to prove code allocation-free.
gk_library(gk_alloc_counter SOURCES alloc_counter.cpp PUBLIC_DEPS Eigen3::Eigen)
