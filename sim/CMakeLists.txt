crowdbench_add_library(sim
  SOURCES world.cc
  PUBLIC_DEPS mujoco::mujoco Eigen3::Eigen crowdbench::scenes crowdbench::crowds crowdbench::robot
              crowdbench::common)
