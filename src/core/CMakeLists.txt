# The serial DEM core. It must not see MPI or HDF5: no such include directory
# or library is given to this target, and tests/CMakeLists.txt checks the sources.
add_library(vibrobed_core STATIC
  case_result.cpp
  case_runner.cpp
  health.cpp
  initial_state.cpp
  integrate.cpp
  lane_paths.cpp
  neighbour_list.cpp
  rebuild_criterion.cpp
  scene_checks.cpp
  state_hash.cpp
  step_plan.cpp
  world.cpp
  forces/bonds.cpp
  forces/columns.cpp
  forces/fields.cpp
  forces/kernels_lanes2.cpp
  forces/pairs.cpp
  forces/walls.cpp
  measure/bed_geometry.cpp
  measure/bed_measurer.cpp
  measure/bed_scalars.cpp
  measure/cell_edges.cpp
  measure/flow_tracker.cpp
  measure/noise_floor.cpp
  measure/stationarity.cpp
  measure/statistics.cpp
  measure/strobe_monitors.cpp
  measure/surface_level.cpp)
add_library(vibrobed::core ALIAS vibrobed_core)
# The wider lane paths (include/vibrobed/core/lanes.hpp): the 4- and 8-lane
# kernels, each in a translation unit of its own compiled for its instruction
# set; lane_paths.cpp picks one at run time. Everything else stays portable.
include(CheckCXXCompilerFlag)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  check_cxx_compiler_flag(-mavx2 VIBROBED_CXX_HAS_MAVX2)
  check_cxx_compiler_flag(-mavx512f VIBROBED_CXX_HAS_MAVX512F)
  if(VIBROBED_CXX_HAS_MAVX2)
    target_sources(vibrobed_core PRIVATE forces/kernels_lanes4.cpp)
    set_source_files_properties(forces/kernels_lanes4.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
    target_compile_definitions(vibrobed_core PRIVATE VIBROBED_HAVE_LANES4)
  endif()
  if(VIBROBED_CXX_HAS_MAVX512F)
    target_sources(vibrobed_core PRIVATE forces/kernels_lanes8.cpp)
    set_source_files_properties(forces/kernels_lanes8.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f")
    target_compile_definitions(vibrobed_core PRIVATE VIBROBED_HAVE_LANES8)
  endif()
endif()
target_include_directories(vibrobed_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
# Eigen (header only) for the stress tensors of the bed measurements; private:
# no public core header includes it.
target_link_libraries(vibrobed_core PRIVATE $<BUILD_INTERFACE:Eigen3::Eigen>)
# The bitwise-determinism claims (same bits for any rank count, lane width and
# -march) need the arithmetic exactly as written: no fused multiply-add
# contraction, which GCC otherwise allows (-ffp-contract=fast) as soon as the
# target has FMA (e.g. VIBROBED_NATIVE). PUBLIC, because the core's public
# headers hold arithmetic that is compiled in the consumers' translation units
# (the contact law's templates, VesselMotion's drive), so the case code, the
# tests and the bench must get the same bits as the core.
# Optimisation is left to the build type (Release: -O3): an extra -O3 here
# built bit-identical objects in Release.
target_compile_options(vibrobed_core PUBLIC -ffp-contract=off PRIVATE ${VIBROBED_WARNINGS})

# Installed and exported as vibrobed::core (find_package(vibrobed), top
# CMakeLists.txt) with its public headers: the build tree's include directory
# above is for this tree only, the installed one is <prefix>/include.
include(GNUInstallDirs)
set_property(TARGET vibrobed_core PROPERTY INTERFACE_INCLUDE_DIRECTORIES
             $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(vibrobed_core PUBLIC cxx_std_20)
set_target_properties(vibrobed_core PROPERTIES EXPORT_NAME core)
install(TARGETS vibrobed_core EXPORT vibrobedTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/vibrobed/core DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vibrobed)
