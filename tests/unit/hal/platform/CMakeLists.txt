# hal/platform: the periodic thread (deadline spacing, stats, stop) and the latency histogram.
gk_test(test_hal_platform SOURCES test_platform.cpp DEPS gk_hal_platform LABELS hal threads TIMEOUT 60)
