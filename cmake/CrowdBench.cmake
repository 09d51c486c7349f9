# One library per folder (perception's methods each have their own): crowdbench_<name>, aliased
# crowdbench::<name>. Without SOURCES the library is headers only (an INTERFACE target).
function(crowdbench_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(ARG_SOURCES)
    add_library(crowdbench_${name} STATIC ${ARG_SOURCES})
    target_include_directories(crowdbench_${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(crowdbench_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
    target_compile_options(crowdbench_${name} PRIVATE -Wall -Wextra)
  else()
    add_library(crowdbench_${name} INTERFACE)
    target_include_directories(crowdbench_${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(crowdbench_${name} INTERFACE ${ARG_PUBLIC_DEPS})
  endif()
  add_library(crowdbench::${name} ALIAS crowdbench_${name})
endfunction()

# A GoogleTest executable registered with CTest. LABELS: unit | scenario.
function(crowdbench_add_test name)
  cmake_parse_arguments(ARG "" "LABEL;TIMEOUT" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 600)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS ${ARG_LABEL} TIMEOUT ${ARG_TIMEOUT})
  if(CROWDBENCH_TEST_ENVIRONMENT)
    set_tests_properties(${name} PROPERTIES ENVIRONMENT "${CROWDBENCH_TEST_ENVIRONMENT}")
  endif()
endfunction()

# Checking builds. Both instrument every target of the build folder, so they live in their own
# (build-asan/, build-fuzz/); the flags go on the command line after the build type's.
if(CROWDBENCH_SANITIZE AND CROWDBENCH_FUZZ)
  message(FATAL_ERROR "CROWDBENCH_SANITIZE and CROWDBENCH_FUZZ want separate build folders")
endif()
# Under ASan (__SANITIZE_ADDRESS__) Eigen stops trusting malloc's 16-byte alignment and puts its
# own offset in front of every aligned block, while the prebuilt PCL frees the blocks it gets
# from the bench's inline templates with plain free(): a bad-free in
# pcl::ConcaveHull::reconstruct that no normal build has. glibc's malloc and ASan's both align
# to 16, which is all Eigen needs without AVX; its own assert (asserts are on) checks that.
set(CROWDBENCH_CHECK_DEFINES -DEIGEN_MALLOC_ALREADY_ALIGNED=1 -D_GLIBCXX_ASSERTIONS)
if(CROWDBENCH_SANITIZE)
  # ASan + UBSan, every UB report fatal; float-cast-overflow is not in GCC's `undefined` group
  # (a NaN or out-of-range double cast to int). -O1 -g keeps stacks exact and the suite fast;
  # with a Debug build type asserts stay on, and _GLIBCXX_ASSERTIONS adds libstdc++'s bounds
  # checks (operator[] inside a vector's capacity, front() of an empty one), which ASan misses.
  set(CROWDBENCH_SANITIZE_FLAGS -fsanitize=address,undefined,float-cast-overflow
      -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${CROWDBENCH_SANITIZE_FLAGS} -O1 -g ${CROWDBENCH_CHECK_DEFINES})
  add_link_options(${CROWDBENCH_SANITIZE_FLAGS})

  # The tests' environment (ctest sets it, so `ctest --test-dir build-asan` runs as CI does):
  # every report fatal with its full stack, leaks checked at exit.
  set(CROWDBENCH_TEST_ENVIRONMENT
      "ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1:strict_string_checks=1:detect_odr_violation=2"
      "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1:report_error_type=1")
  # Mesa's software driver (swrast_dri.so: llvmpipe) keeps a few 56-byte blocks behind its own
  # globals and is unloaded at eglTerminate; LSan then reports them at exit with no stack to
  # name (the module is gone). Loaded up front, it stays resident, its globals keep the blocks
  # reachable, and no suppression is needed. GCC's dynamic ASan runtime must come first.
  set(CROWDBENCH_EGL_DRIVER /usr/lib/x86_64-linux-gnu/dri/swrast_dri.so CACHE FILEPATH
      "EGL driver the sanitizer tests keep loaded (empty: none)")
  set(preload "")
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE libasan OUTPUT_STRIP_TRAILING_WHITESPACE)
    set(preload "${libasan} ")
  endif()
  if(CROWDBENCH_EGL_DRIVER AND EXISTS "${CROWDBENCH_EGL_DRIVER}")
    list(APPEND CROWDBENCH_TEST_ENVIRONMENT "LD_PRELOAD=${preload}${CROWDBENCH_EGL_DRIVER}")
  endif()
endif()
if(CROWDBENCH_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CROWDBENCH_FUZZ needs clang with libFuzzer (CXX=clang++-16)")
  endif()
  # Libraries get the coverage hooks and sanitizers; the fuzz target adds libFuzzer's main.
  set(CROWDBENCH_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  add_compile_options(-fsanitize=fuzzer-no-link ${CROWDBENCH_FUZZ_SANITIZERS} -O1 -g
                      ${CROWDBENCH_CHECK_DEFINES})
  add_link_options(${CROWDBENCH_FUZZ_SANITIZERS})
endif()
