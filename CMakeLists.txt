# fdcosim: finite–discrete element co-simulation of buried pipes.
# One build of the whole tree; see DESIGN in README.md for the layout.
cmake_minimum_required(VERSION 3.19)  # FindHDF5 gives hdf5::hdf5

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

project(fdcosim VERSION 0.1.0 LANGUAGES CXX C)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(FDCOSIM_OPENMP "Parallelise the DEM hot loops with OpenMP" ON)
option(FDCOSIM_MPI "Distributed DEM runs (MPI domain decomposition, Open MPI)" ON)
option(FDCOSIM_SANITIZED_TESTS "Build the protocol fuzz test with AddressSanitizer/UBSan" ON)
option(FDCOSIM_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(fdcosim_build_options)

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)  # CRC-32 of checkpoint files (fdcosim::common)
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} $ENV{DEAL_II_DIR})  # fe_solver's mesh only
if(NOT TARGET ${DEAL_II_TARGET_RELEASE})
  include(${DEAL_II_TARGET_CONFIG})  # the imported deal.II targets with their dependencies
endif()
find_package(GTest REQUIRED)
find_package(PkgConfig REQUIRED)
include(fdcosim_zmq)
if(NOT TARGET fdcosim::zmq)
  message(FATAL_ERROR "libzmq not found (zmq.h: ${FDCOSIM_ZMQ_INCLUDE_DIR}, library: ${FDCOSIM_ZMQ_LIBRARY}); "
                      "install libzmq3-dev (tools/setup-debian.sh)")
endif()
find_package(cppzmq REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
# every JSON file the programs write (summary.json, fe_summary.json, dem_summary.json);
# 3.9 for ordered_json, which keeps the keys in the order they were set
find_package(nlohmann_json 3.9 REQUIRED)
if(FDCOSIM_OPENMP)
  find_package(OpenMP REQUIRED)
endif()
if(FDCOSIM_MPI)
  # the DEM's domain decomposition (dem_solver/README.md): MPI's C API from
  # C++, without the deprecated C++ bindings (so a C++-only project links it)
  set(MPI_CXX_SKIP_MPICXX TRUE)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()

enable_testing()
include(GoogleTest)

# Dependencies point one way: protocol <- coupler, protocol <- fe_solver,
# protocol <- dem_solver; common (the HDF5 helper) <- each of them. The DEM
# never sees deal.II.
add_subdirectory(common)
add_subdirectory(protocol)
add_subdirectory(coupler)
add_subdirectory(dem_solver)
add_subdirectory(fe_solver)
add_subdirectory(tests)
add_subdirectory(bench)

# install(): libraries, executables, headers and the CMake package
# (find_package(fdcosim) gives fdcosim::protocol, fdcosim::dem, fdcosim::fe, ...).
include(fdcosim_install)
