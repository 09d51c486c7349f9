add_executable(frame_bench frame_bench.cc)
target_link_libraries(frame_bench PRIVATE crowdbench::apps benchmark::benchmark)
target_compile_definitions(frame_bench PRIVATE CROWDBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_options(frame_bench PRIVATE -Wall -Wextra)

add_executable(crowd_bench crowd_bench.cc)
target_link_libraries(crowd_bench PRIVATE crowdbench::crowds benchmark::benchmark)
target_compile_options(crowd_bench PRIVATE -Wall -Wextra)
