file(GLOB CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(core_tests ${CORE_TEST_SOURCES})
target_link_libraries(core_tests PRIVATE vibrobed_core GTest::gtest_main)
target_include_directories(core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(core_tests PRIVATE -O2)
# Long physics checks carry the "long" label; run them with ctest -L long.
gtest_discover_tests(core_tests
  TEST_FILTER "-*Long*"
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "core")
gtest_discover_tests(core_tests
  TEST_FILTER "*Long*"
  TEST_PREFIX "long."
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "long")
