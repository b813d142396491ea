# sim/scenarios: one lockstep session per feature (host task + ground truth + report), each one
# gk_sim_<feature> target. vision comes before servo, which reports on its producer.
foreach(dir vision servo explore demo)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
