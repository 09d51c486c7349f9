crowdbench_add_library(scenes
  SOURCES hall.cc
  PUBLIC_DEPS Eigen3::Eigen crowdbench::common)
