# sim/scenarios: one lockstep session per feature (host task + ground truth + report), each one
# gk_sim_<feature> target. vision comes before servo, which reports on its producer; grasp runs both.
foreach(dir vision servo grasp explore demo)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
