# gripkit grasp: the host side of the link (host/link: client, names, wire poses), bus factory, platform
# clock and the cell configuration (host.key). Nothing of the simulator.
target_link_libraries(gripkit PRIVATE gk_host_link gk_fw_config gk_backends gk_hal_platform)
