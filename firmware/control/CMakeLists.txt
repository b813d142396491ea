# firmware/control: pure control algorithms (Config + State + step()). hal/base and fixed-size Eigen only.
gk_library(gk_fw_control FIRMWARE
  SOURCES
    math_types.cpp
    arm_kinematics.cpp
    ik_dls.cpp
    time_scaling.cpp
    trajectory.cpp
    force_stop.cpp
    collision_detector.cpp
    safety_supervisor.cpp
    grasp_sequencer.cpp
    reconfiguration.cpp
    potential_field.cpp
    hand_kinematics.cpp
    vmc.cpp
    visual_servo.cpp
    affordance_plan.cpp
    affordance_execution.cpp
  PUBLIC_DEPS gk_hal_base Eigen3::Eigen)
