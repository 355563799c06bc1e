# Scene and campaign file parser tests. The source dir is passed in so tests can
# read campaigns/ (the shipped files) and tests/bad_inputs/ (the malformed corpus).
include(GoogleTest)
file(GLOB SCENE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(scene_tests ${SCENE_TEST_SOURCES})
target_link_libraries(scene_tests PRIVATE vibrobed_scene GTest::gtest_main)
target_compile_definitions(scene_tests PRIVATE VIBROBED_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(scene_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "scene")
