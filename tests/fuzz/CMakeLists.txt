# libFuzzer target of the scenario parser (CROWDBENCH_FUZZ=ON, clang; scripts/fuzz.sh runs it).
add_executable(scenario_fuzz scenario_fuzz.cc)
target_link_libraries(scenario_fuzz PRIVATE crowdbench::apps)
target_compile_options(scenario_fuzz PRIVATE -fsanitize=fuzzer -Wall -Wextra)
target_link_options(scenario_fuzz PRIVATE -fsanitize=fuzzer)
