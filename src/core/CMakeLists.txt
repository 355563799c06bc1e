# The serial DEM core. It must not see MPI or HDF5: no such include directory
# or library is given to this target, and tests/CMakeLists.txt checks the sources.
add_library(vibrobed_core STATIC
  case_result.cpp
  case_runner.cpp
  health.cpp
  initial_state.cpp
  integrate.cpp
  neighbour_list.cpp
  rebuild_criterion.cpp
  scene_checks.cpp
  state_hash.cpp
  step_plan.cpp
  world.cpp
  forces/bonds.cpp
  forces/columns.cpp
  forces/fields.cpp
  forces/pairs.cpp
  forces/walls.cpp
  measure/bed_geometry.cpp
  measure/bed_measurer.cpp
  measure/bed_scalars.cpp
  measure/flow_tracker.cpp
  measure/noise_floor.cpp
  measure/stationarity.cpp
  measure/statistics.cpp
  measure/strobe_monitors.cpp
  measure/surface_level.cpp)
add_library(vibrobed::core ALIAS vibrobed_core)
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
