# gripkit-sim: the plant and the emulated CAN devices as a process (lockstep or paced to the wall clock).
add_executable(gripkit-sim main.cpp)
target_include_directories(gripkit-sim PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gripkit-sim PRIVATE gk_sim_lockstep gk_backends gk_hal_platform CLI11::CLI11)
# --camera-socket: the stereo camera streamer (tools/gripkit/cmd_vision.cmake).
target_link_libraries(gripkit-sim PRIVATE gk_vision_producer)
gk_warnings(gripkit-sim)
install(TARGETS gripkit-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
