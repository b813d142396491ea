# gk_host_link: the host side of the host link, shared by every host (gripkit run, demo, grasp, vision,
# explore and the HIL tests): the client (ISO-TP + codec over any CanBus), the names of the wire vocabulary
# for output and JSON, and the world TCP <-> wire flange pose conversion. Only hal layers below it: a host
# that talks to a robot links no simulator.
gk_library(gk_host_link
  SOURCES host_link_client.cpp vocabulary.cpp wire_pose.cpp
  PUBLIC_DEPS gk_hal_protocol gk_hal_api gk_hal_base Eigen3::Eigen)
