# gk_host_vision: calibrated stereo pair, coloured-ball marker detection, triangulation, constellation hand pose
# and the per-frame pipeline producing VisionMeasurements (OpenCV 4); the stereo frame stream over a Unix socket.
find_package(nlohmann_json 3 REQUIRED)
gk_library(gk_host_vision
  SOURCES stereo_calibration.cpp marker_detector.cpp stereo_triangulation.cpp hand_pose.cpp vision_pipeline.cpp camera_stream.cpp
  PUBLIC_DEPS gk_hal_api gk_opencv Eigen3::Eigen
  DEPS nlohmann_json::nlohmann_json)
