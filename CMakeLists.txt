cmake_minimum_required(VERSION 3.25)
# C is enabled because find_package(HDF5 COMPONENTS C) needs it.
project(scour VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Sanitizer build for the unit tests -DCMAKE_BUILD_TYPE=Sanitize
set(CMAKE_CXX_FLAGS_SANITIZE "-O1 -g -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all")
set(CMAKE_EXE_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")
set(CMAKE_SHARED_LINKER_FLAGS_SANITIZE "-fsanitize=address,undefined")

add_compile_options(-Wall -Wextra)
# Math functions do not set errno, and floating-point operations are not assumed to trap
# (nothing here reads errno or enables traps): loops with sqrt, divisions and selects can
# then be vectorised (fluid/src/pair_batch.hpp). Neither option changes a value: each
# operation is still the IEEE one, and sums are never reordered.
add_compile_options(-fno-math-errno -fno-trapping-math)

option(SCOUR_BUILD_TESTS "Build the GoogleTest suite" ON)
# libFuzzer target bench/fuzz_case (clang only; bench/fuzz_case.sh configures it): every
# library is instrumented for coverage and AddressSanitizer.
option(SCOUR_FUZZ "Build the libFuzzer target of the case reader (needs clang++)" OFF)
if(SCOUR_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SCOUR_FUZZ needs clang++ (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address -g)
  add_link_options(-fsanitize=address)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(CGAL REQUIRED)
# Boost.Math (header-only): the t quantiles of the ensemble statistics.
find_package(Boost REQUIRED)

# SuiteSparse 5.12 on Debian ships no CMake config.
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
add_library(SuiteSparse::cholmod UNKNOWN IMPORTED)
set_target_properties(SuiteSparse::cholmod PROPERTIES
  IMPORTED_LOCATION "${CHOLMOD_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${CHOLMOD_INCLUDE_DIR}")

add_subdirectory(core)
add_subdirectory(fluid)
add_subdirectory(sediment)
add_subdirectory(coupling)
add_subdirectory(scene)
add_subdirectory(io)
add_subdirectory(app)
add_subdirectory(bench)

if(SCOUR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
