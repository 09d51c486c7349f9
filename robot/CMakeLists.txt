crowdbench_add_library(robot
  SOURCES robot.cc
  PUBLIC_DEPS Eigen3::Eigen crowdbench::common)
