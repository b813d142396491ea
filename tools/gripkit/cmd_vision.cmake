# gripkit vision (cmd_vision.cpp): the vision process (directory or socket camera source -> VisionPipeline ->
# VisionMeasurement on the host bus). gripkit run hooks gk_sim_vision's lockstep producer in for scenarios
# with a camera block.
target_link_libraries(gripkit PRIVATE gk_sim_vision gk_host_vision gk_backends)
