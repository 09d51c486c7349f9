# The seam every method shares: the SensorFrame in (render/), the common output (detections,
# groups, group changes) and the Method interface. Each method is a folder below, its own library.
crowdbench_add_library(perception
  PUBLIC_DEPS crowdbench::render Eigen3::Eigen)
