file(GLOB CORE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(core_tests ${CORE_TEST_SOURCES})
target_link_libraries(core_tests PRIVATE vibrobed_core GTest::gtest_main Eigen3::Eigen)
target_include_directories(core_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(core_tests PRIVATE -O2)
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
