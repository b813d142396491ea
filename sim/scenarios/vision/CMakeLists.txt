# gk_sim_vision: the lockstep vision host task (rendered stereo pair -> host/vision pipeline ->
# VisionMeasurement over the host link, with vision faults) and the stereo camera streamer of gripkit-sim.
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)
gk_library(gk_sim_vision
  SOURCES vision_producer.cpp sim_camera_streamer.cpp
  PUBLIC_DEPS gk_sim_session gk_host_vision gk_sim_lockstep gk_sim_devices nlohmann_json::nlohmann_json Threads::Threads)
