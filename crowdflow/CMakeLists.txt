# The crowd method of seed 000 as pure algorithms on the ground plane: DBSCAN of flow vectors,
# occlusion polygon and costmap, group personal space, L*a*b* depth fill, averaged ground plane,
# group tracking; and the method that chains them on the sensor's frames (crowd_flow).
crowdbench_add_library(crowdflow
  SOURCES dbscan.cc polygon.cc costmap.cc occlusion_polygon.cc personal_space.cc lab_fill.cc
          ground_plane_average.cc group_tracker.cc flow_method.cc
  PUBLIC_DEPS crowdbench::perception crowdbench::render crowdbench::common ${OpenCV_LIBS} Eigen3::Eigen
  PRIVATE_DEPS pcl_surface)
