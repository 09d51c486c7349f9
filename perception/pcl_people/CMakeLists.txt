# PCL's own people detector (Munaro & Menegatti, seed 002's ref. [8]) as a peer baseline:
# pcl::people::GroundBasedPeopleDetectionApp with its HOG linear SVM trained on the bench's data.
crowdbench_add_library(pcl_people
  SOURCES hog_features.cc hog_svm.cc pcl_people.cc
  PUBLIC_DEPS crowdbench::perception crowdbench::ground_plane ${CROWDBENCH_PCL_LIBS} ${OpenCV_LIBS}
  PRIVATE_DEPS crowdbench::common)
target_include_directories(crowdbench_pcl_people SYSTEM PUBLIC ${PCL_INCLUDE_DIRS}
                           ${OpenCV_INCLUDE_DIRS})
# pcl/people/person_cluster.h includes pcl/visualization/pcl_visualizer.h, i.e. VTK: a
# compile-only stand-in (pcl_shim/) shadows it. Only for the sources that include pcl/people/*
# (this library's; a test that does adds the same folder): the public headers do not.
target_include_directories(crowdbench_pcl_people BEFORE PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/pcl_shim)
