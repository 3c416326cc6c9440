cmake_minimum_required(VERSION 3.25)
project(cpsm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(CPSM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Tests, benchmarks, examples and the command-line tool are built when cpsm is the top-level
# project, not when another project adds it with add_subdirectory or FetchContent.
option(CPSM_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(CPSM_CLI "Build the cpsm command-line tool" ${PROJECT_IS_TOP_LEVEL})
option(CPSM_EXAMPLES "Build the example programs" ${PROJECT_IS_TOP_LEVEL})
set(CPSM_PYTHON AUTO CACHE STRING "Build the Python module: ON, OFF or AUTO (when pybind11 is found)")
option(CPSM_INSTALL "Generate the install rules (library, headers, CMake package, CLI)" ON)
option(CPSM_FUZZ "Build the libFuzzer targets (clang; everything with ASan + UBSan)" OFF)
if(PROJECT_IS_TOP_LEVEL)
  set(CPSM_BENCHMARKS AUTO CACHE STRING "Build the benchmarks: ON, OFF or AUTO (when Google Benchmark is found)")
else()
  set(CPSM_BENCHMARKS OFF CACHE STRING "Build the benchmarks: ON, OFF or AUTO (when Google Benchmark is found)")
endif()

option(CPSM_WERROR "Treat warnings as errors (scripts/test's optimised build)" OFF)
add_compile_options(-Wall -Wextra)
if(CPSM_WERROR)
  add_compile_options(-Werror)
endif()
if(CPSM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

if(CPSM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CPSM_FUZZ=ON needs clang (CXX=clang++): libFuzzer is clang's")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Boost 1.74 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(RSVG REQUIRED IMPORTED_TARGET librsvg-2.0 cairo)

if(CPSM_TESTS)
  enable_testing()
endif()
include(GNUInstallDirs)
configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/cpsm/version.hpp @ONLY)

# cpsm::cpsm: planning, scheduling, verifying, simulating, the formats. Its public headers use
# only the standard library, so every dependency is private (a static library still lists
# them for linking; cpsmConfig.cmake finds them).
file(GLOB_RECURSE CPSM_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER CPSM_SOURCES EXCLUDE REGEX "/src/render/")
add_library(cpsm ${CPSM_SOURCES})
add_library(cpsm::cpsm ALIAS cpsm)
target_include_directories(cpsm
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE src)
target_link_libraries(cpsm PRIVATE Boost::headers fmt::fmt yaml-cpp nlohmann_json::nlohmann_json TBB::tbb PNG::PNG)
target_compile_features(cpsm PUBLIC cxx_std_20)
# Position-independent, so that the Python module (a shared object) can link the static library.
set_target_properties(cpsm PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME cpsm)

# cpsm::render: the pictures (SVG, PNG through librsvg and cairo) and the animation (HTML), kept
# apart so that a program that only plans does not link librsvg.
file(GLOB CPSM_RENDER_SOURCES CONFIGURE_DEPENDS src/render/*.cpp)
add_library(cpsm_render ${CPSM_RENDER_SOURCES})
add_library(cpsm::render ALIAS cpsm_render)
target_include_directories(cpsm_render PRIVATE src)
target_link_libraries(cpsm_render PUBLIC cpsm PRIVATE Boost::headers fmt::fmt nlohmann_json::nlohmann_json PkgConfig::RSVG)
set_target_properties(cpsm_render PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME render)

if(CPSM_CLI)
  file(GLOB CPSM_CLI_SOURCES CONFIGURE_DEPENDS apps/cpsm/*.cpp)
  add_executable(cpsm_cli ${CPSM_CLI_SOURCES})
  set_target_properties(cpsm_cli PROPERTIES OUTPUT_NAME cpsm)
  target_link_libraries(cpsm_cli PRIVATE cpsm cpsm_render CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt TBB::tbb)
endif()

if(CPSM_INSTALL)
  include(CMakePackageConfigHelpers)
  install(TARGETS cpsm cpsm_render EXPORT cpsmTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY include/cpsm ${PROJECT_BINARY_DIR}/include/cpsm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT cpsmTargets NAMESPACE cpsm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cpsm)
  configure_package_config_file(cmake/cpsmConfig.cmake.in ${PROJECT_BINARY_DIR}/cpsmConfig.cmake
                                INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cpsm)
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/cpsmConfigVersion.cmake COMPATIBILITY SameMinorVersion)
  install(FILES ${PROJECT_BINARY_DIR}/cpsmConfig.cmake ${PROJECT_BINARY_DIR}/cpsmConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cpsm)
  if(CPSM_CLI)
    install(TARGETS cpsm_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
  install(FILES LICENSE README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
endif()

# Not with the sanitizers: a Python interpreter would have to preload their runtimes.
if(NOT CPSM_PYTHON STREQUAL "OFF" AND NOT CPSM_SANITIZE AND NOT CPSM_FUZZ)
  # Debian's interpreter, where python3-numpy and python3-pytest are, unless one is named
  # (-DPython_EXECUTABLE=...), also when another python3 comes first on PATH.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3 QUIET COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG QUIET)
  if(pybind11_FOUND AND Python_FOUND)
    add_subdirectory(python)
  elseif(CPSM_PYTHON STREQUAL "ON")
    message(FATAL_ERROR "CPSM_PYTHON=ON but pybind11 or Python's development files were not found (Debian: pybind11-dev python3-dev)")
  endif()
endif()

if(CPSM_EXAMPLES)
  add_executable(cpsm_example_solve examples/solve.cpp)
  target_link_libraries(cpsm_example_solve PRIVATE cpsm)
endif()

if(CPSM_TESTS)
  add_subdirectory(tests)
endif()
if(CPSM_TESTS OR CPSM_FUZZ)
  add_subdirectory(fuzz)
endif()

if(NOT CPSM_BENCHMARKS STREQUAL "OFF")
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  elseif(CPSM_BENCHMARKS STREQUAL "ON")
    message(FATAL_ERROR "CPSM_BENCHMARKS=ON but Google Benchmark was not found")
  endif()
endif()
