# dem_solver/: the DEM soil process. A library (fdcosim_dem: particles,
# contact law, neighbour search, walls and surfaces, integrator, packings,
# output) and a thin main (fdcosim-dem). It never depends on deal.II.
#
# Every src/*.cpp belongs to the library; app/*.cpp make the executable.

file(GLOB FDCOSIM_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(fdcosim_dem ${FDCOSIM_DEM_SOURCES})
add_library(fdcosim::dem ALIAS fdcosim_dem)
target_include_directories(fdcosim_dem PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(fdcosim_dem PUBLIC cxx_std_17)
# nlohmann_json (header only) writes summary.json; a user of the installed
# library does not need it, hence BUILD_INTERFACE.
target_link_libraries(fdcosim_dem PUBLIC Eigen3::Eigen fdcosim_common
                                  PRIVATE $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
fdcosim_build_options(fdcosim_dem)
if(TARGET fdcosim_case)
  target_link_libraries(fdcosim_dem PUBLIC fdcosim_case)
endif()
# The contact kernel's block arithmetic (src/pair_lanes.hpp) vectorises only
# when sqrt need not set errno and a floating-point operation under a
# condition may be computed in every lane; neither changes a result.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/simulation.cpp PROPERTIES COMPILE_OPTIONS
                              "-fno-math-errno;-fno-trapping-math")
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
  if(TARGET fdcosim_participant)
    target_link_libraries(fdcosim-dem PRIVATE fdcosim_participant)
  elseif(TARGET fdcosim_protocol)
    target_link_libraries(fdcosim-dem PRIVATE fdcosim_protocol)
  endif()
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
