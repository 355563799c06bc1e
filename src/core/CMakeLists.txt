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
  single_contact.cpp
  state_hash.cpp
  step_plan.cpp
  world.cpp
  forces/bonds.cpp
  forces/fields.cpp
  forces/pairs.cpp
  forces/walls.cpp
  measure/flow_tracker.cpp
  measure/statistics.cpp
  measure/strobe_monitors.cpp
  measure/surface_level.cpp)
add_library(vibrobed::core ALIAS vibrobed_core)
target_include_directories(vibrobed_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
# The bitwise-determinism claims (same bits for any rank count, lane width and
# -march) need the arithmetic exactly as written: no fused multiply-add
# contraction, which GCC otherwise allows (-ffp-contract=fast) as soon as the
# target has FMA (e.g. VIBROBED_NATIVE). PUBLIC, because the core's public
# headers hold arithmetic that is compiled in the consumers' translation units
# (the contact law's templates, VesselMotion's drive), so the case code, the
# tests and the bench must get the same bits as the core.
# Optimisation is left to the build type (Release: -O3): an extra -O3 here
# built bit-identical objects in Release.
target_compile_options(vibrobed_core PUBLIC -ffp-contract=off)
