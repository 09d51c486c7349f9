# RANSAC ground plane in the camera frame: shared by euclidean_clusters and crowd_flow.
crowdbench_add_library(ground_plane
  SOURCES ground_plane.cc
  PUBLIC_DEPS Eigen3::Eigen ${CROWDBENCH_PCL_LIBS})
target_include_directories(crowdbench_ground_plane SYSTEM PUBLIC ${PCL_INCLUDE_DIRS})
