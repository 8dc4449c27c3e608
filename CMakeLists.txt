cmake_minimum_required(VERSION 3.25)
project(bisnav VERSION 0.1.0 LANGUAGES CXX)

# bisnav — navigation appliance for bi-steerable cars. Targets only; every module states its
# allowed dependencies with target_link_libraries (see docs/architecture.md).

option(BISNAV_WERROR "Treat warnings as errors" ON)
set(BISNAV_SANITIZE "" CACHE STRING "Sanitizers, e.g. address,undefined")
option(BISNAV_WEB "Build the web UI with npm/vite and install it for bisnavd" OFF)
option(BISNAV_BENCH "Build the Google Benchmark executables" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_library(bisnav_warnings INTERFACE)
target_compile_options(bisnav_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(BISNAV_WERROR)
  target_compile_options(bisnav_warnings INTERFACE -Werror)
endif()
# GCC 12 reports false -Wrestrict positives inside libstdc++'s std::string operator+ at -O2/-O3
# (GCC PR 105329 / 105651, fixed in GCC 13); they depend on inlining, not on our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(bisnav_warnings INTERFACE -Wno-restrict)
endif()
if(BISNAV_SANITIZE)
  add_compile_options(-fsanitize=${BISNAV_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${BISNAV_SANITIZE})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS system filesystem serialization)
find_package(ompl REQUIRED)
find_package(octomap REQUIRED)
# OpenCV from Debian's per-module -dev packages (libopencv-dev would pull ~150 packages): imported
# targets opencv_core, opencv_imgproc, opencv_imgcodecs, and OpenCV_LIBS listing them.
find_path(BISNAV_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
set(OpenCV_LIBS "")
foreach(cv_module core imgproc imgcodecs)
  find_library(BISNAV_OPENCV_${cv_module} opencv_${cv_module} REQUIRED)
  add_library(opencv_${cv_module} UNKNOWN IMPORTED)
  set_target_properties(opencv_${cv_module} PROPERTIES IMPORTED_LOCATION ${BISNAV_OPENCV_${cv_module}}
    INTERFACE_INCLUDE_DIRECTORIES ${BISNAV_OPENCV_INCLUDE})
  list(APPEND OpenCV_LIBS opencv_${cv_module})
endforeach()
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
find_package(spdlog REQUIRED)

include_directories(${PROJECT_SOURCE_DIR})
add_compile_definitions(BISNAV_VERSION="${PROJECT_VERSION}" BISNAV_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_subdirectory(navigation)
add_subdirectory(drivers)
add_subdirectory(server)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

if(BISNAV_WEB AND EXISTS ${PROJECT_SOURCE_DIR}/web/CMakeLists.txt)
  add_subdirectory(web)
endif()

add_subdirectory(packaging)
