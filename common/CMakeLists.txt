crowdbench_add_library(common
  SOURCES error.cc files.cc interrupt.cc config.cc config_yaml.cc config_schema.cc
  PUBLIC_DEPS mujoco::mujoco yaml-cpp Eigen3::Eigen
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
# The bench's version, written into the marker of every output folder.
target_compile_definitions(crowdbench_common PRIVATE CROWDBENCH_VERSION="${PROJECT_VERSION}")
