crowdbench_add_library(perception
  SOURCES ground_plane.cc euclidean_clusters.cc
  PUBLIC_DEPS crowdbench::render ${CROWDBENCH_PCL_LIBS})
