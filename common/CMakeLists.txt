crowdbench_add_library(common
  SOURCES error.cc files.cc
  PUBLIC_DEPS mujoco::mujoco Eigen3::Eigen)
