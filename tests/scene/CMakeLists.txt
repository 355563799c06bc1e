# Scene and campaign file parser tests. The source dir is passed in so tests can
# read campaigns/ (the shipped files) and tests/bad_inputs/ (the malformed corpus).
include(GoogleTest)
add_executable(scene_tests
  bad_inputs_test.cpp
  base_scene_test.cpp
  bed_keys_test.cpp
  campaign_test.cpp
  defaults_test.cpp
  effects_test.cpp
  errors_test.cpp
  limits_test.cpp
  overrides_test.cpp
  shipped_files_test.cpp)
target_compile_options(scene_tests PRIVATE ${VIBROBED_WARNINGS})
target_link_libraries(scene_tests PRIVATE vibrobed::scene vibrobed::testing GTest::gtest_main)
target_compile_definitions(scene_tests PRIVATE VIBROBED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(scene_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "scene")
