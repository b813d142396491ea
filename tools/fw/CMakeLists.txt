# gripkit-fw: the firmware as a Linux process on real buses, ticked by gk_hal_platform's periodic thread.
add_executable(gripkit-fw main.cpp)
target_include_directories(gripkit-fw PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gripkit-fw PRIVATE gk_fw_runtime gk_fw_config gk_backends gk_hal_platform CLI11::CLI11
                                         nlohmann_json::nlohmann_json)
gk_warnings(gripkit-fw)
install(TARGETS gripkit-fw RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
