crowdbench_add_test(geometry_test SOURCES common/geometry_test.cc DEPS crowdbench::common)
crowdbench_add_test(motion_test SOURCES crowds/motion_test.cc DEPS crowdbench::crowds)
crowdbench_add_test(score_test SOURCES scoring/score_test.cc DEPS crowdbench::scoring)
crowdbench_add_test(detection_ap_test SOURCES scoring/detection_ap_test.cc DEPS crowdbench::scoring)
crowdbench_add_test(head_score_test SOURCES scoring/head_score_test.cc DEPS crowdbench::scoring)
crowdbench_add_test(tracking_test SOURCES scoring/tracking_test.cc DEPS crowdbench::scoring)
crowdbench_add_test(depth_sensor_test SOURCES render/depth_sensor_test.cc render/noise_field_test.cc
                    render/registration_test.cc DEPS crowdbench::render)
crowdbench_add_test(renderer_test SOURCES render/renderer_test.cc DEPS crowdbench::render)
crowdbench_add_test(scenario_test SOURCES apps/scenario_test.cc DEPS crowdbench::apps)
crowdbench_add_test(cli_test SOURCES apps/cli_test.cc DEPS crowdbench::common)
target_compile_definitions(cli_test PRIVATE CROWDBENCH_BINARY="$<TARGET_FILE:crowdbench>")
add_dependencies(cli_test crowdbench)
crowdbench_add_test(scenario_runs_test SOURCES scenarios/scenario_runs_test.cc DEPS crowdbench::apps
                    LABEL scenario)
crowdbench_add_test(crowd_test SOURCES crowds/crowd_test.cc DEPS crowdbench::crowds)
crowdbench_add_test(navigation_test SOURCES crowds/navigation_test.cc crowds/walls_test.cc
                    DEPS crowdbench::crowds)
crowdbench_add_test(crowd_scenario_test SOURCES crowds/crowd_scenario_test.cc DEPS crowdbench::apps
                    LABEL scenario)
crowdbench_add_test(body_test SOURCES crowds/body_test.cc DEPS crowdbench::render crowdbench::scoring)
crowdbench_add_test(sensor_check_test SOURCES apps/sensor_check_test.cc DEPS crowdbench::apps
                    LABEL scenario)
crowdbench_add_test(sensor_compare_test SOURCES apps/sensor_compare_test.cc DEPS crowdbench::apps)
target_compile_definitions(sensor_compare_test PRIVATE CROWDBENCH_BINARY="$<TARGET_FILE:crowdbench>")
add_dependencies(sensor_compare_test crowdbench)
crowdbench_add_test(ground_plane_test SOURCES perception/ground_plane/ground_plane_test.cc
                    DEPS crowdbench::ground_plane)
crowdbench_add_test(euclidean_clusters_test
                    SOURCES perception/euclidean_clusters/euclidean_clusters_test.cc
                    DEPS crowdbench::euclidean_clusters)
crowdbench_add_test(head_detector_test SOURCES perception/head_detector/head_detector_test.cc
                    DEPS crowdbench::head_detector crowdbench::common)
crowdbench_add_test(pcl_people_test SOURCES perception/pcl_people/pcl_people_test.cc
                    DEPS crowdbench::pcl_people crowdbench::common)
# The test includes pcl/people/* itself: the stand-in for PCL's visualiser header (no VTK).
target_include_directories(pcl_people_test BEFORE PRIVATE
                           ${PROJECT_SOURCE_DIR}/perception/pcl_people/pcl_shim)
foreach(part dbscan occlusion_polygon personal_space lab_fill ground_plane_average group_tracker)
  crowdbench_add_test(${part}_test SOURCES perception/crowd_flow/${part}_test.cc
                      DEPS crowdbench::crowd_flow)
endforeach()
crowdbench_add_test(crowd_score_test SOURCES scoring/crowd_score_test.cc
                    DEPS crowdbench::scoring crowdbench::crowd_flow)
crowdbench_add_test(config_test SOURCES common/config_test.cc DEPS crowdbench::common)
crowdbench_add_test(schema_doc_test SOURCES apps/schema_doc_test.cc DEPS crowdbench::apps)
crowdbench_add_test(output_safety_test SOURCES apps/output_safety_test.cc DEPS crowdbench::common
                    TIMEOUT 300)
target_compile_definitions(output_safety_test PRIVATE CROWDBENCH_BINARY="$<TARGET_FILE:crowdbench>")
add_dependencies(output_safety_test crowdbench)
crowdbench_add_test(robot_test SOURCES robot/robot_test.cc DEPS crowdbench::robot)
crowdbench_add_test(crowd_check_test SOURCES apps/crowd_check_test.cc DEPS crowdbench::apps
                    LABEL scenario)
crowdbench_add_test(export_test SOURCES apps/export_test.cc DEPS crowdbench::apps TIMEOUT 600)
target_compile_definitions(export_test PRIVATE CROWDBENCH_BINARY="$<TARGET_FILE:crowdbench>")
add_dependencies(export_test crowdbench)
crowdbench_add_test(train_test SOURCES apps/train_test.cc DEPS crowdbench::apps nlohmann_json::nlohmann_json TIMEOUT 2400)
target_compile_definitions(train_test PRIVATE CROWDBENCH_BINARY="$<TARGET_FILE:crowdbench>")
add_dependencies(train_test crowdbench)
crowdbench_add_test(suite_test SOURCES apps/suite_test.cc DEPS crowdbench::apps TIMEOUT 600)
target_compile_definitions(suite_test PRIVATE CROWDBENCH_BINARY="$<TARGET_FILE:crowdbench>")
add_dependencies(suite_test crowdbench)
crowdbench_add_test(head_train_test SOURCES apps/head_train_test.cc DEPS crowdbench::apps nlohmann_json::nlohmann_json TIMEOUT 1800)
target_compile_definitions(head_train_test PRIVATE CROWDBENCH_BINARY="$<TARGET_FILE:crowdbench>")
add_dependencies(head_train_test crowdbench)
crowdbench_add_test(aid_net_test SOURCES perception/aid_net/aid_net_test.cc
                    DEPS crowdbench::aid_net crowdbench::common ${TORCH_LIBRARIES})
set_target_properties(aid_net_test PROPERTIES CXX_STANDARD 17)  # it includes torch (perception/aid_net)
crowdbench_add_test(depth_proposals_test SOURCES perception/depth_proposals/depth_proposals_test.cc
                    DEPS crowdbench::depth_proposals crowdbench::common)
crowdbench_add_test(proposal_net_test SOURCES perception/proposal_net/proposal_net_test.cc
                    DEPS crowdbench::proposal_net crowdbench::common ${TORCH_LIBRARIES})
set_target_properties(proposal_net_test PROPERTIES CXX_STANDARD 17)  # it includes torch (perception/proposal_net)
crowdbench_add_test(mobility_aids_tracker_test SOURCES perception/mobility_aids/tracker_test.cc
                    DEPS crowdbench::mobility_aids)
crowdbench_add_test(sweep_test SOURCES apps/sweep_test.cc DEPS crowdbench::apps nlohmann_json::nlohmann_json TIMEOUT 900)
target_compile_definitions(sweep_test PRIVATE CROWDBENCH_BINARY="$<TARGET_FILE:crowdbench>")
add_dependencies(sweep_test crowdbench)
# Shards of a sweep as a Slurm job array on a single-node Slurm the test starts itself (root,
# slurm-wlm and munge: scripts/setup.sh); reported as skipped without them.
add_test(NAME sweep_slurm_test COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/apps/sweep_slurm_test.sh $<TARGET_FILE:crowdbench>)
set_tests_properties(sweep_slurm_test PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS unit)
if(CROWDBENCH_TEST_ENVIRONMENT)
  set_tests_properties(sweep_slurm_test PROPERTIES ENVIRONMENT "${CROWDBENCH_TEST_ENVIRONMENT}")
endif()
# The bench's own report-level scenario checks, as a user's CI job runs a suite (docs/suites.md).
add_test(NAME scenario_suite
         COMMAND crowdbench test configs/suites/scenarios.yaml --jobs 2 --out ${CMAKE_BINARY_DIR}/scenario_suite
                 --junit ${CMAKE_BINARY_DIR}/scenario_suite.xml
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(scenario_suite PROPERTIES LABELS scenario TIMEOUT 600)
if(CROWDBENCH_TEST_ENVIRONMENT)
  set_tests_properties(scenario_suite PROPERTIES ENVIRONMENT "${CROWDBENCH_TEST_ENVIRONMENT}")
endif()
crowdbench_add_test(edge_cases_test SOURCES apps/edge_cases_test.cc DEPS crowdbench::apps nlohmann_json::nlohmann_json TIMEOUT 900)
target_compile_definitions(edge_cases_test PRIVATE CROWDBENCH_BINARY="$<TARGET_FILE:crowdbench>")
add_dependencies(edge_cases_test crowdbench)
