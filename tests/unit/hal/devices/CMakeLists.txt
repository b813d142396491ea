gk_test(test_hal_device_api SOURCES test_device_api.cpp DEPS gk_hal_api)
gk_test(test_host_link_codec SOURCES test_host_link_codec.cpp DEPS gk_hal_protocol)
gk_test(test_cia402_arm SOURCES test_cia402_arm.cpp DEPS gk_hal_devices gk_backend_inproc)
gk_test(test_allegro_hand SOURCES test_allegro_hand.cpp DEPS gk_hal_devices gk_backend_inproc)
gk_test(test_smp_gripper SOURCES test_smp_gripper.cpp DEPS gk_hal_devices gk_backend_inproc)
gk_test(test_ati_ft_sensor SOURCES test_ati_ft_sensor.cpp DEPS gk_hal_devices gk_backend_inproc)
gk_test(test_host_link_endpoint SOURCES test_host_link_endpoint.cpp DEPS gk_hal_devices gk_backend_inproc)
gk_test(test_host_link_security SOURCES test_host_link_security.cpp DEPS gk_hal_devices gk_backend_inproc)
# The drivers are built without RTTI (FIRMWARE); UBSan's vptr check in a test TU would need their typeinfo.
foreach(t test_hal_device_api test_host_link_codec test_cia402_arm test_allegro_hand test_smp_gripper
          test_ati_ft_sensor test_host_link_endpoint test_host_link_security)
  target_compile_options(${t} PRIVATE -fno-sanitize=vptr)
endforeach()
