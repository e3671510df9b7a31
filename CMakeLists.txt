cmake_minimum_required(VERSION 3.22)
project(radmatch VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(RADMATCH_WERROR "Treat warnings as errors" OFF)
option(RADMATCH_NATIVE "Optimise for this machine (-march=native)" OFF)
# The Python module alone (pyproject.toml sets it for `pip install .`): the library, the codec
# module and python/'s extension; no command-line tool, tests or benchmarks.
option(RADMATCH_PYTHON_ONLY "Build only the library and the Python module" OFF)
if(RADMATCH_PYTHON_ONLY)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)  # the static layers go into a shared extension
  find_program(RADMATCH_CCACHE ccache)
  if(RADMATCH_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
    set(CMAKE_CXX_COMPILER_LAUNCHER ${RADMATCH_CCACHE})
  endif()
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(JPEG REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(NOT RADMATCH_PYTHON_ONLY)
  find_package(CLI11 REQUIRED)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
endif()

# Warnings for our own targets only.
add_library(radmatch_warnings INTERFACE)
target_compile_options(radmatch_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-deprecated-enum-enum-conversion)
if(RADMATCH_WERROR)
  target_compile_options(radmatch_warnings INTERFACE -Werror)
endif()
add_library(radmatch_opt INTERFACE)
if(RADMATCH_NATIVE)
  target_compile_options(radmatch_opt INTERFACE -march=native)
endif()

# The library: one static target per folder of src/, linked in layers (docs/architecture.md):
#   geometry <- camera, solvers <- refine <- robust <- pipeline <- report
#   io <- imaging <- features <- pipeline
# Each target sees only its own headers and those of the targets it links: its include root
# is a folder of the build holding one link to its source folder, so `#include "robust/x.h"`
# from a folder that does not link radmatch_robust fails to compile.
function(radmatch_layer name)
  cmake_parse_arguments(L "" "" "PUBLIC;PRIVATE" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cpp)
  set(root ${CMAKE_BINARY_DIR}/layers/${name})
  file(MAKE_DIRECTORY ${root})
  file(CREATE_LINK ${CMAKE_SOURCE_DIR}/src/${name} ${root}/${name} SYMBOLIC)
  if(sources)
    add_library(radmatch_${name} STATIC ${sources})
    target_include_directories(radmatch_${name} PUBLIC ${root})
    target_link_libraries(radmatch_${name} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE} radmatch_warnings radmatch_opt)
  else()
    add_library(radmatch_${name} INTERFACE)
    target_include_directories(radmatch_${name} INTERFACE ${root})
    target_link_libraries(radmatch_${name} INTERFACE ${L_PUBLIC})
  endif()
endfunction()

radmatch_layer(geometry PUBLIC Eigen3::Eigen)
target_compile_definitions(radmatch_geometry PUBLIC RADMATCH_VERSION="${PROJECT_VERSION}")
radmatch_layer(camera PUBLIC radmatch_geometry)
radmatch_layer(solvers PUBLIC radmatch_geometry)
radmatch_layer(refine PUBLIC radmatch_geometry PRIVATE Ceres::ceres)
radmatch_layer(robust PUBLIC radmatch_refine radmatch_solvers radmatch_camera)
radmatch_layer(io PUBLIC Eigen3::Eigen)
# Not imgcodecs: its ~140 shared libraries cost ~90 ms at every start. JPEG and PNG are
# decoded through libjpeg and libpng (src/imaging/codecs.cpp); other formats and all encoding
# go through the module below, loaded on first use.
radmatch_layer(imaging PUBLIC radmatch_io radmatch_camera opencv_core opencv_imgproc
               PRIVATE JPEG::JPEG PNG::PNG ZLIB::ZLIB ${CMAKE_DL_LIBS})
target_include_directories(radmatch_imaging SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
radmatch_layer(features PUBLIC radmatch_imaging radmatch_io opencv_core opencv_features2d opencv_flann opencv_calib3d)

radmatch_layer(pipeline PUBLIC radmatch_robust radmatch_features radmatch_imaging)
radmatch_layer(report PUBLIC radmatch_pipeline radmatch_io nlohmann_json::nlohmann_json)

# Everything, for the command-line tool, the tests and the benchmarks.
add_library(radmatch_lib INTERFACE)
target_link_libraries(radmatch_lib INTERFACE radmatch_pipeline radmatch_report)

# OpenCV's imgcodecs behind two C functions (plugins/opencv_codecs.cpp), dlopen'ed by the
# library from the executable's folder (or from where the build put it).
add_library(radmatch_opencv_codecs MODULE ${CMAKE_SOURCE_DIR}/plugins/opencv_codecs.cpp)
set_target_properties(radmatch_opencv_codecs PROPERTIES PREFIX "lib" OUTPUT_NAME radmatch_opencv_codecs
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
target_link_libraries(radmatch_opencv_codecs PRIVATE opencv_imgcodecs opencv_videoio opencv_core radmatch_warnings radmatch_opt)
target_include_directories(radmatch_opencv_codecs SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_definitions(radmatch_imaging PRIVATE RADMATCH_CODECS_MODULE_PATH="$<TARGET_FILE:radmatch_opencv_codecs>")
add_dependencies(radmatch_imaging radmatch_opencv_codecs)

if(RADMATCH_PYTHON_ONLY)
  add_subdirectory(python)
  return()
endif()

# Synthetic scenes with ground truth.
file(GLOB RADMATCH_SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/data-synth/*.cpp)
add_library(radmatch_synth STATIC ${RADMATCH_SYNTH_SOURCES})
target_include_directories(radmatch_synth PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(radmatch_synth PUBLIC radmatch_lib PRIVATE radmatch_warnings radmatch_opt)

# The command-line tool.
file(GLOB RADMATCH_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/*.cpp)
add_executable(radmatch ${RADMATCH_APP_SOURCES})
target_link_libraries(radmatch PRIVATE radmatch_lib radmatch_synth CLI11::CLI11 radmatch_warnings radmatch_opt)
include(${CMAKE_SOURCE_DIR}/cmake/install.cmake)

# Tests: one executable per tests/test_*.cpp, with the shared support code.
enable_testing()
include(GoogleTest)
file(GLOB RADMATCH_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/support/*.cpp)
add_library(radmatch_test_support STATIC ${RADMATCH_TEST_SUPPORT})
target_include_directories(radmatch_test_support PUBLIC ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(radmatch_test_support PUBLIC radmatch_synth ${OpenCV_LIBS} opencv_videoio GTest::gtest PRIVATE radmatch_warnings)
target_compile_definitions(radmatch_test_support PRIVATE RADMATCH_BINARY="$<TARGET_FILE:radmatch>")
file(GLOB RADMATCH_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_*.cpp)
foreach(test_src ${RADMATCH_TESTS})
  get_filename_component(test_name ${test_src} NAME_WE)
  add_executable(${test_name} ${test_src})
  target_link_libraries(${test_name} PRIVATE radmatch_test_support GTest::gtest_main radmatch_warnings radmatch_opt)
  target_compile_definitions(${test_name} PRIVATE
    RADMATCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    RADMATCH_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    RADMATCH_BINARY="$<TARGET_FILE:radmatch>")
  add_dependencies(${test_name} radmatch)
  gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60)
endforeach()

# Benchmarks: bench/solvers/*.cpp make radmatch_bench_solvers; other bench/*.cpp one target each.
file(GLOB RADMATCH_BENCH_SOLVERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/solvers/*.cpp)
if(RADMATCH_BENCH_SOLVERS)
  add_executable(radmatch_bench_solvers ${RADMATCH_BENCH_SOLVERS})
  target_link_libraries(radmatch_bench_solvers PRIVATE radmatch_synth ${OpenCV_LIBS} benchmark::benchmark benchmark::benchmark_main radmatch_warnings radmatch_opt)
endif()
file(GLOB RADMATCH_BENCH_PROGRAMS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
foreach(bench_src ${RADMATCH_BENCH_PROGRAMS})
  get_filename_component(bench_name ${bench_src} NAME_WE)
  add_executable(bench_${bench_name} ${bench_src})
  target_link_libraries(bench_${bench_name} PRIVATE radmatch_synth ${OpenCV_LIBS} opencv_videoio radmatch_warnings radmatch_opt)
  target_compile_definitions(bench_${bench_name} PRIVATE RADMATCH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endforeach()

# The OpenCV baseline of bench_pair_real: OpenCV alone, so its start-up cost is OpenCV's.
add_executable(bench_pair_baseline_opencv ${CMAKE_SOURCE_DIR}/bench/baseline/pair_baseline_opencv.cpp)
target_link_libraries(bench_pair_baseline_opencv PRIVATE ${OpenCV_LIBS} radmatch_warnings radmatch_opt)
target_include_directories(bench_pair_baseline_opencv SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(bench_pair_real bench_pair_baseline_opencv radmatch)

# The layers hold: a lower layer cannot include an upper one's headers (Layering.UpwardInclude
# expects the build to fail), while the same file builds once the upper layer is linked
# (Layering.UpwardIncludeControl), so the failure is the layering's and not a typo.
add_executable(layering_upward_include EXCLUDE_FROM_ALL ${CMAKE_SOURCE_DIR}/tests/layering/upward_include.cpp)
target_link_libraries(layering_upward_include PRIVATE radmatch_solvers)
add_executable(layering_upward_include_control EXCLUDE_FROM_ALL ${CMAKE_SOURCE_DIR}/tests/layering/upward_include.cpp)
target_link_libraries(layering_upward_include_control PRIVATE radmatch_solvers radmatch_refine)
add_test(NAME Layering.UpwardInclude
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layering_upward_include)
set_tests_properties(Layering.UpwardInclude PROPERTIES WILL_FAIL TRUE RESOURCE_LOCK layering)
add_test(NAME Layering.UpwardIncludeControl
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layering_upward_include_control)
set_tests_properties(Layering.UpwardIncludeControl PROPERTIES RESOURCE_LOCK layering)
