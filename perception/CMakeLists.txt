# The seam every method shares: the SensorFrame in (render/), the common output (detections,
# groups, group changes), the Method interface and the registry methods describe themselves in. Each method is a folder below, its own library.
crowdbench_add_library(perception
  SOURCES registry.cc
  PUBLIC_DEPS crowdbench::render crowdbench::common Eigen3::Eigen)
