crowdbench_add_library(scoring
  SOURCES score.cc
  PUBLIC_DEPS crowdbench::sim Eigen3::Eigen)
