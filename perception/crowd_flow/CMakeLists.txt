# Seed 000's crowd method (crowd_flow): pure algorithms on the ground plane — DBSCAN of flow
# vectors, occlusion polygon and costmap, group personal space, L*a*b* depth fill, averaged ground
# plane, group tracking — and the Method that chains them on the sensor's frames, with its own
# output (flow samples, group regions, costmap) beside the common one.
crowdbench_add_library(crowd_flow
  SOURCES dbscan.cc polygon.cc costmap.cc occlusion_polygon.cc personal_space.cc lab_fill.cc
          ground_plane_average.cc group_tracker.cc flow_method.cc
  PUBLIC_DEPS crowdbench::perception crowdbench::ground_plane crowdbench::render crowdbench::common
              ${OpenCV_LIBS} Eigen3::Eigen
  PRIVATE_DEPS pcl_surface)
