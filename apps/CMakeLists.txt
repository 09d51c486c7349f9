# The default scenario is compiled in from configs/default.yaml (re-read when the file changes).
set(default_yaml ${PROJECT_SOURCE_DIR}/configs/default.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${default_yaml})
file(READ ${default_yaml} CROWDBENCH_DEFAULT_SCENARIO_YAML)
configure_file(default_scenario.inc.in ${CMAKE_CURRENT_BINARY_DIR}/generated/default_scenario.inc @ONLY)

# The scenario reader alone: it links the crowd and the depth sensor model only (it reads every
# module's parameter struct from headers), so the parser's fuzz target builds without the
# renderer, perception and scoring.
crowdbench_add_library(scenario
  SOURCES scenario.cc
  PUBLIC_DEPS crowdbench::crowds crowdbench::depth_sensor crowdbench::common Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp)
target_include_directories(crowdbench_scenario PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_include_directories(crowdbench_scenario SYSTEM PUBLIC ${PCL_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS})

crowdbench_add_library(apps
  SOURCES runner.cc report.cc pictures.cc gallery.cc sensor_check.cc step_sweep.cc
  PUBLIC_DEPS crowdbench::scenario crowdbench::scoring crowdbench::crowdflow crowdbench::perception
              crowdbench::render crowdbench::sim crowdbench::crowds yaml-cpp
              nlohmann_json::nlohmann_json)

add_executable(crowdbench main.cc)
set_target_properties(crowdbench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(crowdbench PRIVATE crowdbench::apps CLI11::CLI11)
target_compile_options(crowdbench PRIVATE -Wall -Wextra)
