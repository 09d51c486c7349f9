crowdbench_add_test(motion_test SOURCES crowds/motion_test.cc DEPS crowdbench::crowds)
crowdbench_add_test(score_test SOURCES scoring/score_test.cc DEPS crowdbench::scoring)
crowdbench_add_test(depth_sensor_test SOURCES render/depth_sensor_test.cc DEPS crowdbench::render)
crowdbench_add_test(renderer_test SOURCES render/renderer_test.cc DEPS crowdbench::render)
crowdbench_add_test(scenario_test SOURCES apps/scenario_test.cc DEPS crowdbench::apps)
crowdbench_add_test(cli_test SOURCES apps/cli_test.cc DEPS crowdbench::common)
target_compile_definitions(cli_test PRIVATE CROWDBENCH_BINARY="$<TARGET_FILE:crowdbench>")
add_dependencies(cli_test crowdbench)
crowdbench_add_test(scenario_runs_test SOURCES scenarios/scenario_runs_test.cc DEPS crowdbench::apps
                    LABEL scenario)
crowdbench_add_test(euclidean_clusters_test SOURCES perception/euclidean_clusters_test.cc
                    DEPS crowdbench::perception)
crowdbench_add_test(crowd_test SOURCES crowds/crowd_test.cc DEPS crowdbench::crowds)
crowdbench_add_test(crowd_scenario_test SOURCES crowds/crowd_scenario_test.cc DEPS crowdbench::apps
                    LABEL scenario)
crowdbench_add_test(body_test SOURCES crowds/body_test.cc DEPS crowdbench::render)
crowdbench_add_test(sensor_check_test SOURCES apps/sensor_check_test.cc DEPS crowdbench::apps
                    LABEL scenario)
crowdbench_add_test(dbscan_test SOURCES crowdflow/dbscan_test.cc DEPS crowdbench::crowdflow)
crowdbench_add_test(occlusion_polygon_test SOURCES crowdflow/occlusion_polygon_test.cc
                    DEPS crowdbench::crowdflow)
crowdbench_add_test(personal_space_test SOURCES crowdflow/personal_space_test.cc
                    DEPS crowdbench::crowdflow)
crowdbench_add_test(lab_fill_test SOURCES crowdflow/lab_fill_test.cc DEPS crowdbench::crowdflow)
crowdbench_add_test(ground_plane_average_test SOURCES crowdflow/ground_plane_average_test.cc
                    DEPS crowdbench::crowdflow)
crowdbench_add_test(group_tracker_test SOURCES crowdflow/group_tracker_test.cc
                    DEPS crowdbench::crowdflow)
crowdbench_add_test(crowd_score_test SOURCES scoring/crowd_score_test.cc DEPS crowdbench::scoring)
crowdbench_add_test(output_safety_test SOURCES apps/output_safety_test.cc DEPS crowdbench::common
                    TIMEOUT 300)
target_compile_definitions(output_safety_test PRIVATE CROWDBENCH_BINARY="$<TARGET_FILE:crowdbench>")
add_dependencies(output_safety_test crowdbench)
