crowdbench_add_library(render
  SOURCES egl_context.cc renderer.cc depth_sensor.cc noise_field.cc cloud.cc registration.cc frame_source.cc
  PUBLIC_DEPS crowdbench::sim ${OpenCV_LIBS} ${CROWDBENCH_PCL_LIBS} Eigen3::Eigen
  PRIVATE_DEPS OpenGL::EGL OpenGL::GL Threads::Threads)
target_include_directories(crowdbench_render SYSTEM PUBLIC ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})
# The per-pixel sensor loops select between values instead of branching; without trapping maths
# GCC may turn those selects into vector blends (FP exceptions are never enabled here).
set_source_files_properties(depth_sensor.cc PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
