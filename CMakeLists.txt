cmake_minimum_required(VERSION 3.21)

# One version source: include/bimanual/version.hpp.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/include/bimanual/version.hpp" _bimanual_version_header)
foreach(_part MAJOR MINOR PATCH)
  string(REGEX MATCH "#define BIMANUAL_VERSION_${_part} ([0-9]+)" _ "${_bimanual_version_header}")
  set(_bimanual_version_${_part} "${CMAKE_MATCH_1}")
endforeach()

project(bimanual
  VERSION ${_bimanual_version_MAJOR}.${_bimanual_version_MINOR}.${_bimanual_version_PATCH}
  DESCRIPTION "Header-mostly C++20 library for verified two-handed task planning"
  LANGUAGES CXX)

cmake_policy(SET CMP0077 NEW)

option(BIMANUAL_BUILD_TESTS "Build the bimanual tests" ${PROJECT_IS_TOP_LEVEL})
option(BIMANUAL_BUILD_EXAMPLES "Build the bimanual examples and tools" ${PROJECT_IS_TOP_LEVEL})
option(BIMANUAL_BUILD_BENCHMARKS "Build the benchmarks when Google Benchmark is found" ${PROJECT_IS_TOP_LEVEL})
option(BIMANUAL_INSTALL "Generate the install target" ${PROJECT_IS_TOP_LEVEL})
option(BIMANUAL_BUILD_OPENAI "Build bimanual::openai, the OpenAI-compatible client over libcurl" ON)

include(GNUInstallDirs)

# Sanitizers for this project's own tests and tools (top level only), e.g. "address,undefined".
set(BIMANUAL_SANITIZE "" CACHE STRING "Sanitizers for tests and tools, e.g. address,undefined")
if(BIMANUAL_SANITIZE AND PROJECT_IS_TOP_LEVEL)
  add_compile_options(-fsanitize=${BIMANUAL_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${BIMANUAL_SANITIZE})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)

# The library: headers only, C++20, Eigen and nlohmann_json.
add_library(bimanual INTERFACE)
add_library(bimanual::bimanual ALIAS bimanual)
target_compile_features(bimanual INTERFACE cxx_std_20)
target_include_directories(bimanual INTERFACE
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
target_link_libraries(bimanual INTERFACE Eigen3::Eigen nlohmann_json::nlohmann_json)

# The compiled parts (the libcurl client), each its own target.
if(BIMANUAL_BUILD_OPENAI)
  add_subdirectory(src)
endif()

# Where the shipped skill prototypes live, for tools and tests.
set(BIMANUAL_SKILLS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/skills")

if(BIMANUAL_BUILD_EXAMPLES)
  add_subdirectory(tools)
  add_subdirectory(examples)
endif()

if(BIMANUAL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(BIMANUAL_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "bimanual: Google Benchmark not found; benchmarks are not built")
  endif()
endif()

if(BIMANUAL_INSTALL)
  include(cmake/install.cmake)
endif()
