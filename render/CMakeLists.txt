# The Kinect models on their own (OpenCV and Eigen, no renderer): the scenario parser needs them
# for the sensor's range without the EGL, MuJoCo and PCL side.
crowdbench_add_library(depth_sensor
  SOURCES depth_sensor.cc
  PUBLIC_DEPS crowdbench::common opencv_core opencv_imgproc Eigen3::Eigen
  PRIVATE_DEPS Threads::Threads)
target_include_directories(crowdbench_depth_sensor SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
# The per-pixel sensor loops select between values instead of branching; without trapping maths
# GCC may turn those selects into vector blends (FP exceptions are never enabled here).
set_source_files_properties(depth_sensor.cc PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")

crowdbench_add_library(render
  SOURCES egl_context.cc renderer.cc cloud.cc frame_source.cc
  PUBLIC_DEPS crowdbench::depth_sensor crowdbench::sim ${OpenCV_LIBS} ${CROWDBENCH_PCL_LIBS}
              Eigen3::Eigen
  PRIVATE_DEPS OpenGL::EGL OpenGL::GL Threads::Threads)
target_include_directories(crowdbench_render SYSTEM PUBLIC ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
