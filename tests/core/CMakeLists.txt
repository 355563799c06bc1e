add_executable(core_tests
  bed_measures_test.cpp
  bed_test.cpp
  cell_edges_test.cpp
  blowup_guard_test.cpp
  contact_test.cpp
  determinism_test.cpp
  energy_test.cpp
  free_grain_test.cpp
  golden_hash_test.cpp
  integrator_test.cpp
  lane_paths_test.cpp
  lane_selection_test.cpp
  measure_test.cpp
  neighbour_disc_test.cpp
  neighbour_test.cpp
  noise_floor_test.cpp
  paper_case_long_test.cpp
  smoke_test.cpp
  stability_test.cpp
  stationarity_test.cpp
  step_plan_test.cpp
  stiffness_scale_test.cpp
  tube_walls_test.cpp)
target_link_libraries(core_tests PRIVATE vibrobed::core vibrobed::testing GTest::gtest_main Eigen3::Eigen)
# src/core for the private helpers that lane_selection_test (simd.hpp) and
# cell_edges_test (measure/cell_edges.hpp) check.
target_include_directories(core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src/core)
target_compile_options(core_tests PRIVATE ${VIBROBED_WARNINGS})
# That test builds the 4- and 8-lane types in a portable object, where GCC
# emulates them and notes that passing them by value has another ABI than in
# an AVX object: true, and irrelevant inside one object.
set_source_files_properties(lane_selection_test.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")
# Long physics checks carry the "long" label; run them with ctest -L long.
gtest_discover_tests(core_tests
  TEST_FILTER "-*Long*:GoldenStateHash.*"
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "core")
# The committed golden state hash (golden_hash_test.cpp) as one named test: a
# compiler, flag or code change that alters the bits of the core fails it.
add_test(NAME core_golden_state_hash COMMAND core_tests --gtest_filter=GoldenStateHash.*)
set_tests_properties(core_golden_state_hash PROPERTIES LABELS "core")
gtest_discover_tests(core_tests
  TEST_FILTER "*Long*"
  TEST_PREFIX "long."
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "long")
