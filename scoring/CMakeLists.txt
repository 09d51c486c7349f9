crowdbench_add_library(scoring
  SOURCES score.cc crowd_score.cc detection_ap.cc head_score.cc tracking.cc
  PUBLIC_DEPS crowdbench::sim crowdbench::perception ${OpenCV_LIBS} Eigen3::Eigen
              nlohmann_json::nlohmann_json
  PRIVATE_DEPS crowdbench::crowd_flow)
