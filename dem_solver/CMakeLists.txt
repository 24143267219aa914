# dem_solver/: the DEM soil process. A library (fdcosim_dem: particles,
# contact law, neighbour search, walls and surfaces, integrator, packings,
# output) and a thin main (fdcosim-dem). It never depends on deal.II.
#
# The folders are the design (README.md): src/engine (grains, contacts,
# neighbour search, integrator, walls, surfaces), src/io (HDF5, packings,
# states, snapshots) and src/scenes (what a case runs), each depending only
# on those before it; every src/*/*.cpp belongs to the library, and app/*.cpp
# make the executable.

file(GLOB FDCOSIM_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/engine/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/src/io/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/src/scenes/*.cpp)
add_library(fdcosim_dem ${FDCOSIM_DEM_SOURCES})
add_library(fdcosim::dem ALIAS fdcosim_dem)
target_include_directories(fdcosim_dem PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(fdcosim_dem PUBLIC cxx_std_17)
# The scenes read the case file (fdcosim_case) and the pull-out scene takes
# part in a coupled run (fdcosim_participant); the engine uses neither.
# nlohmann_json (header only) writes the summaries; no public header needs it.
target_link_libraries(fdcosim_dem PUBLIC Eigen3::Eigen fdcosim_common fdcosim_case
                                  PRIVATE fdcosim_participant $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
fdcosim_build_options(fdcosim_dem)
# The contact kernel's block arithmetic (src/engine/pair_lanes.hpp) vectorises only
# when sqrt need not set errno and a floating-point operation under a
# condition may be computed in every lane; neither changes a result.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/engine/simulation.cpp PROPERTIES COMPILE_OPTIONS
                              "-fno-math-errno;-fno-trapping-math")
endif()
# MPI likewise: only src/engine/communicator.cpp includes mpi.h.
if(FDCOSIM_MPI)
  target_link_libraries(fdcosim_dem PRIVATE MPI::MPI_CXX)
  target_compile_definitions(fdcosim_dem PRIVATE FDCOSIM_HAVE_MPI=1)
endif()
# OpenMP is the build's choice: no public header uses it.
if(FDCOSIM_OPENMP)
  target_link_libraries(fdcosim_dem PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(fdcosim_dem PRIVATE FDCOSIM_HAVE_OPENMP=1)
endif()

file(GLOB FDCOSIM_DEM_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/*.cpp)
list(FILTER FDCOSIM_DEM_APP_SOURCES EXCLUDE REGEX "/calibrate[^/]*\\.cpp$")
if(FDCOSIM_DEM_APP_SOURCES)
  add_executable(fdcosim-dem ${FDCOSIM_DEM_APP_SOURCES})
  target_link_libraries(fdcosim-dem PRIVATE fdcosim_dem)
  target_compile_definitions(fdcosim-dem PRIVATE FDCOSIM_VERSION="${PROJECT_VERSION}")
  fdcosim_build_options(fdcosim-dem)
endif()

# fdcosim-calibrate: searches the micro-parameters of a triaxial case to
# match target macro properties (`fdcosim calibrate` dispatches to it).
file(GLOB FDCOSIM_CALIBRATE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/app/calibrate*.cpp)
if(FDCOSIM_CALIBRATE_SOURCES)
  add_executable(fdcosim-calibrate ${FDCOSIM_CALIBRATE_SOURCES})
  target_link_libraries(fdcosim-calibrate PRIVATE fdcosim_dem)
  target_compile_definitions(fdcosim-calibrate PRIVATE FDCOSIM_VERSION="${PROJECT_VERSION}")
  fdcosim_build_options(fdcosim-calibrate)
endif()
