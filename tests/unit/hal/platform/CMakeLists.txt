# hal/platform: the periodic thread (deadline spacing, stats, stop) and the latency histogram.
gk_test(test_hal_platform SOURCES test_platform.cpp DEPS gk_hal_platform LABELS hal threads TIMEOUT 60)
# hal/platform/data_dir: where the executables find their data.
gk_test(test_hal_data_dir SOURCES test_data_dir.cpp DEPS gk_hal_platform LABELS hal)
target_compile_definitions(test_hal_data_dir PRIVATE GK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
