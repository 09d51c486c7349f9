crowdbench_add_library(perception
  SOURCES ground_plane.cc euclidean_clusters.cc hog_people.cc
  PUBLIC_DEPS crowdbench::render ${CROWDBENCH_PCL_LIBS})
