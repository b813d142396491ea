# hal/backends/udp: datagram codec (plain unit test) and the bus over real sockets (inside a private
# network namespace via tests/support/netns.sh; ctest reports SKIP when no namespace can be made).

# msgpack-cxx (libmsgpack-cxx-dev, header-only) cross-checks the hand-written codec. Debian 12 installs
# its CMake config as msgpackc-cxx/msgpack-config.cmake (package "msgpack", target msgpackc-cxx);
# upstream >= 6 calls it msgpack-cxx.
find_package(msgpack-cxx CONFIG QUIET)
if(TARGET msgpack-cxx)
  set(GK_MSGPACK_CXX msgpack-cxx)
else()
  find_package(msgpack CONFIG REQUIRED)
  set(GK_MSGPACK_CXX msgpackc-cxx)
endif()

gk_test(test_backend_udp_datagram SOURCES test_datagram.cpp
  DEPS gk_backend_udp gk_test_support ${GK_MSGPACK_CXX})
# The URI factory of hal/backends (no leaf test folder of its own).
gk_test(test_backends_factory SOURCES test_bus_factory.cpp DEPS gk_backends)

# Socket tests: one ctest test running the whole executable inside a private network namespace.
# (Not gk_test: its build-time test discovery would have to create a namespace too.)
add_executable(test_backend_udp_bus test_udp_bus.cpp)
target_link_libraries(test_backend_udp_bus PRIVATE gk_backend_udp gk_backends gk_test_support GTest::gtest GTest::gtest_main)
gk_warnings(test_backend_udp_bus)
add_test(NAME backend.udp.bus COMMAND ${PROJECT_SOURCE_DIR}/tests/support/netns.sh $<TARGET_FILE:test_backend_udp_bus>)
set_tests_properties(backend.udp.bus PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 60 LABELS "unit;netns;threads")
add_dependencies(gk_tests_unit test_backend_udp_bus)
add_dependencies(gk_tests_threads test_backend_udp_bus)

# Decoder as a filter program, for the differential test against python-can (tests/interop/can).
add_executable(udp_datagram_decoder udp_datagram_decoder.cpp)
target_link_libraries(udp_datagram_decoder PRIVATE gk_backend_udp)
gk_warnings(udp_datagram_decoder)
