# Seed 002's pose-invariant head detector (Sec. III): the euclidean_clusters front end, cluster
# slicing, iterative PCA head sections, VFH (pcl_features) and an RBF SVM (OpenCV ml).
crowdbench_add_library(head_detector
  SOURCES extraction.cc head_svm.cc head_detector.cc
  PUBLIC_DEPS crowdbench::perception crowdbench::ground_plane crowdbench::euclidean_clusters
              ${CROWDBENCH_PCL_LIBS} ${OpenCV_LIBS}
  PRIVATE_DEPS crowdbench::common)
target_include_directories(crowdbench_head_detector SYSTEM PUBLIC ${PCL_INCLUDE_DIRS}
                           ${OpenCV_INCLUDE_DIRS})
