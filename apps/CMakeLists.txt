# The default scenario is compiled in from configs/default.yaml (re-read when the file changes).
set(default_yaml ${PROJECT_SOURCE_DIR}/configs/default.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${default_yaml})
file(READ ${default_yaml} CROWDBENCH_DEFAULT_SCENARIO_YAML)
configure_file(default_scenario.inc.in ${CMAKE_CURRENT_BINARY_DIR}/generated/default_scenario.inc @ONLY)

crowdbench_add_library(apps
  SOURCES scenario.cc schema_doc.cc methods.cc runner.cc report.cc tracking_plot.cc head_plot.cc pictures.cc gallery.cc chart.cc depth_stats.cc
          sensor_check.cc sensor_compare.cc step_sweep.cc crowd_measures.cc crowd_check.cc crowd_check_report.cc
          processes.cc sweep.cc edge_cases.cc export.cc export_sequence.cc export_labels.cc export_dataset.cc dataset_reader.cc dataset_heads.cc suite.cc train.cc train_heads.cc train_pcl_people.cc evaluate.cc
  PUBLIC_DEPS crowdbench::scoring crowdbench::crowd_flow crowdbench::euclidean_clusters crowdbench::hog
              crowdbench::head_detector crowdbench::pcl_people
              crowdbench::mobility_aids crowdbench::aid_net crowdbench::proposal_net crowdbench::depth_proposals
              crowdbench::perception crowdbench::render crowdbench::sim
              crowdbench::crowds yaml-cpp nlohmann_json::nlohmann_json
              pcl_io)  # sensor-compare reads a user's organised PCD frames
target_include_directories(crowdbench_apps PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(crowdbench_apps PRIVATE CROWDBENCH_VERSION="${PROJECT_VERSION}")  # export's card

add_executable(crowdbench main.cc)
set_target_properties(crowdbench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(crowdbench PRIVATE crowdbench::apps CLI11::CLI11)
target_compile_options(crowdbench PRIVATE -Wall -Wextra)
