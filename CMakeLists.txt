cmake_minimum_required(VERSION 3.25)
# C is enabled on purpose: Debian 12's PCLConfig pulls in VTK, whose config only finds
# MPI::MPI_C when the C language is on.
project(crowdbench VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(CROWDBENCH_BUILD_TESTS "Build the unit and scenario tests" ON)
option(CROWDBENCH_BUILD_BENCH "Build the Google Benchmark programs" ON)
# Checking builds (docs/testing.md), each in its own build folder:
option(CROWDBENCH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (scripts/sanitize.sh)" OFF)
option(CROWDBENCH_FUZZ "Add the scenario parser's libFuzzer target, clang only (scripts/fuzz.sh)" OFF)

find_package(mujoco REQUIRED)
find_package(OpenGL REQUIRED COMPONENTS EGL)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs video videoio objdetect ml)
find_package(PCL REQUIRED COMPONENTS common filters segmentation sample_consensus kdtree search
             surface io features people)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
# Seed 001's learned detector (perception/aid_net): Debian's libtorch-dev 1.13, CPU only.
find_package(Torch REQUIRED)

# Only the PCL modules the bench uses: PCL_LIBRARIES would drag VTK and Qt onto the link line.
set(CROWDBENCH_PCL_LIBS pcl_common pcl_filters pcl_segmentation pcl_sample_consensus pcl_kdtree
    pcl_search pcl_octree pcl_features pcl_people)

include(cmake/CrowdBench.cmake)

# Modules, in dependency order (each depends only on those above it).
add_subdirectory(common)
add_subdirectory(scenes)
add_subdirectory(crowds)
add_subdirectory(robot)                          # the sensor's carrier and its odometry
add_subdirectory(sim)
add_subdirectory(render)
add_subdirectory(perception)                     # the seam: frame in, common output, Method
add_subdirectory(perception/ground_plane)        # shared by the two point-cloud methods
add_subdirectory(perception/euclidean_clusters)
add_subdirectory(perception/head_detector)       # seed 002: slices, PCA head sections, VFH + SVM
add_subdirectory(perception/pcl_people)          # seed 002's ref. [8]: PCL's own people detector
add_subdirectory(perception/hog)
add_subdirectory(perception/aid_net)            # seed 001: its learned detector (libtorch)
add_subdirectory(perception/depth_proposals)    # seed 001's prior pipeline: depth-cluster proposals
add_subdirectory(perception/proposal_net)       # seed 001's prior pipeline: their crop classifier (libtorch)
add_subdirectory(perception/mobility_aids)      # seed 001: tracker (EKF + HMM), DepthJet, the method
add_subdirectory(perception/crowd_flow)          # seed 000
add_subdirectory(scoring)
add_subdirectory(apps)

if(CROWDBENCH_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(CROWDBENCH_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(CROWDBENCH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
