# gripkit run's visual-servo figures (gk_sim_servo: ground-truth open-loop/servo errors, convergence time).
target_link_libraries(gripkit PRIVATE gk_sim_servo)
