crowdbench_add_library(common
  SOURCES error.cc files.cc config.cc config_yaml.cc config_schema.cc
  PUBLIC_DEPS mujoco::mujoco yaml-cpp Eigen3::Eigen)
