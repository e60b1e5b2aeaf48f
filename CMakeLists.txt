cmake_minimum_required(VERSION 3.25)
project(gust VERSION 0.1.0 DESCRIPTION "Force-resilient quadrotor autonomy stack" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GUST_WERROR "Treat compiler warnings in project code as errors (CI sets this)" OFF)
option(GUST_BUILD_TESTS "Build the tests" ON)
option(GUST_BUILD_BENCH "Build the benchmarks" ON)
# OFF builds only the algorithm libraries and their tests (no IDL, DDS, components or
# apps): quick iteration on one algorithm in its own build folder.
option(GUST_WITH_DDS "Build the DDS types, components and apps" ON)
# Fuzzing build (scripts/fuzz, its own folder build-fuzz/): clang, every target compiled
# with ASan + UBSan and libFuzzer's coverage instrumentation, plus the harnesses of fuzz/.
option(GUST_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang; instruments everything)" OFF)
if(GUST_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GUST_FUZZ=ON needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ (scripts/fuzz does this)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Project code: all warnings. Third-party headers come in through imported targets,
# which CMake treats as SYSTEM, so their warnings stay out.
add_library(gust_warnings INTERFACE)
target_compile_options(gust_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${GUST_WERROR}>:-Werror>
  # GCC 12 reports false -Wrestrict overlaps inside std::string concatenation at -O2
  # (a known GCC 12 regression).
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
if(GUST_WITH_DDS)
  find_package(fastcdr REQUIRED)
  find_package(fastrtps REQUIRED)
  find_program(FASTDDSGEN fastddsgen REQUIRED)
endif()
find_package(Threads REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(octomap REQUIRED)
find_package(Ceres REQUIRED)
# Only the PCL parts we use: io/visualization would pull in VTK.
find_package(PCL 1.13 REQUIRED COMPONENTS common filters kdtree search octree)

# Version string for --version, from git when available; -DGUST_GIT_DESCRIBE=... gives it
# where the sources come without .git (the container image build, scripts/image).
if(NOT GUST_GIT_DESCRIBE)
  execute_process(COMMAND git describe --always --dirty WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
    OUTPUT_VARIABLE GUST_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(NOT GUST_GIT_DESCRIBE)
  set(GUST_GIT_DESCRIBE "unknown")
endif()
set(GUST_VERSION_STRING "${PROJECT_VERSION} (${GUST_GIT_DESCRIBE})")

if(GUST_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

if(GUST_WITH_DDS)
  add_subdirectory(idl)
endif()

# Each component folder holds its algorithm library and its thin component class.
set(GUST_ALL_COMPONENTS core msgs sim mapping force_estimator frontend corridor nmpc record closed_loop launch viz ros2_bridge px4)
set(GUST_COMPONENTS ${GUST_ALL_COMPONENTS} CACHE STRING
  "Component folders to build (all by default; a subset speeds up work on one part)")
foreach(c IN LISTS GUST_COMPONENTS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/components/${c}/CMakeLists.txt)
    add_subdirectory(components/${c})
  endif()
endforeach()

if(GUST_WITH_DDS)
  add_subdirectory(apps)
endif()

if(GUST_WITH_DDS)
  add_subdirectory(fuzz)
endif()
if(GUST_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(GUST_BUILD_BENCH)
  add_subdirectory(bench)
endif()
