# gk_host_tactile: tactile exploration supervisor (qhull faces -> ExploreCommand), the contact set with
# its overflow policy, grasp affordances from tactile point sets, and a kinematic exploration
# loop around firmware/control's potential field, and the host's exploration flow (start, attractors, stop,
# affordances, execute).
find_package(Qhull REQUIRED)
gk_library(gk_host_tactile
  SOURCES contact_set.cpp exploration_supervisor.cpp affordances.cpp kinematic_explorer.cpp explore_flow.cpp
  PUBLIC_DEPS gk_fw_control gk_hal_api Eigen3::Eigen
  DEPS Qhull::qhull_r gk_host_decomposition)
