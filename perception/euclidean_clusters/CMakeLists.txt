# The size-only people detector of seed 002 (Sec. III-A–C): Euclidean clusters above the floor.
crowdbench_add_library(euclidean_clusters
  SOURCES euclidean_clusters.cc
  PUBLIC_DEPS crowdbench::perception crowdbench::ground_plane ${CROWDBENCH_PCL_LIBS}
  PRIVATE_DEPS crowdbench::common)
