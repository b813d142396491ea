# gripkit run on explore scenarios: the exploration session of tools/explore (gk_tool_explore).
target_link_libraries(gripkit PRIVATE gk_tool_explore)
