cmake_minimum_required(VERSION 3.25)
project(shoal VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

set(SHOAL_DDS "fastdds" CACHE STRING "DDS implementation for services: fastdds or cyclonedds")
set_property(CACHE SHOAL_DDS PROPERTY STRINGS fastdds cyclonedds)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Protobuf REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Threads REQUIRED)

include(CTest)
include(cmake/shoal.cmake)

# Headers are included from the repository root ("common/ga/elite_ga.h");
# generated protobuf headers from the build root ("proto/shoal/network.pb.h").
set(SHOAL_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wno-sign-conversion)

add_subdirectory(proto)
add_subdirectory(config)
add_subdirectory(common)
add_subdirectory(tools)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
