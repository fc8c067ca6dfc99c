cmake_minimum_required(VERSION 3.25)
project(shoal VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Several paths must agree bit for bit (a network's batched and single
# passes, the GA's lanes and a World): a multiply-add fused in one and not in
# another would break that, so never fuse (GCC's default in ISO mode, said
# once for every compiler and -march).
add_compile_options(-ffp-contract=off)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

set(SHOAL_DDS "fastdds" CACHE STRING "DDS implementation for services: fastdds or cyclonedds")
set_property(CACHE SHOAL_DDS PROPERTY STRINGS fastdds cyclonedds)

option(SHOAL_WERROR "Treat the project's warnings as errors (CI builds with it)" OFF)
option(SHOAL_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(SHOAL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# libFuzzer targets (tests/fuzz), for clang only: every library is
# instrumented for coverage and checked by ASan and UBSan.
option(SHOAL_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; tools/fuzz)" OFF)
if(SHOAL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SHOAL_FUZZ needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}: tools/fuzz configures it")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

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
find_package(PkgConfig REQUIRED)
# FFTW ships no CMake config on Debian; single precision is plenty for band powers.
pkg_check_modules(FFTW REQUIRED IMPORTED_TARGET fftw3f)
find_package(ALSA REQUIRED)

# DDS vendors: both are built when installed (tools/install-deps installs
# both); SHOAL_DDS picks the default a process uses when no --dds is given.
find_package(fastcdr QUIET)
find_package(fastrtps QUIET)
find_program(FASTDDSGEN fastddsgen)
find_package(CycloneDDS QUIET)
find_program(IDLC idlc HINTS /usr/bin)
set(SHOAL_HAVE_FASTDDS OFF)
if(fastrtps_FOUND AND fastcdr_FOUND AND FASTDDSGEN)
  set(SHOAL_HAVE_FASTDDS ON)
endif()
set(SHOAL_HAVE_CYCLONEDDS OFF)
if(CycloneDDS_FOUND AND IDLC)
  set(SHOAL_HAVE_CYCLONEDDS ON)
  # Debian keeps Cyclone's DDS-Security plugins off the loader's path.
  find_path(SHOAL_CYCLONE_SECURITY_DIR libdds_security_auth.so
    PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/libddsc0debian /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE} /usr/lib
    NO_DEFAULT_PATH)
endif()
if(NOT SHOAL_DDS MATCHES "^(fastdds|cyclonedds)$")
  message(FATAL_ERROR "SHOAL_DDS = '${SHOAL_DDS}': expected fastdds or cyclonedds")
endif()
if(SHOAL_DDS STREQUAL "fastdds" AND NOT SHOAL_HAVE_FASTDDS)
  message(FATAL_ERROR "SHOAL_DDS = fastdds, but Fast DDS (libfastrtps-dev libfastcdr-dev fastddsgen) is not installed: run tools/install-deps")
endif()
if(SHOAL_DDS STREQUAL "cyclonedds" AND NOT SHOAL_HAVE_CYCLONEDDS)
  message(FATAL_ERROR "SHOAL_DDS = cyclonedds, but Cyclone DDS (cyclonedds-dev cyclonedds-tools) is not installed: run tools/install-deps")
endif()
message(STATUS "shoal: Fast DDS ${SHOAL_HAVE_FASTDDS}, Cyclone DDS ${SHOAL_HAVE_CYCLONEDDS}, default ${SHOAL_DDS}")

include(CTest)
include(cmake/shoal.cmake)

# Headers are included from the repository root ("common/ga/elite_ga.h");
# generated protobuf headers from the build root ("idl/proto/shoal/network.pb.h").
set(SHOAL_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wno-sign-conversion)
if(SHOAL_WERROR)
  list(APPEND SHOAL_WARNINGS -Werror)
endif()

add_subdirectory(idl)
add_subdirectory(config)
add_subdirectory(common)
add_subdirectory(services)
add_subdirectory(tools)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
add_subdirectory(tests/fuzz)
shoal_check_layering()
