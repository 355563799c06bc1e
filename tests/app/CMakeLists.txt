# Tests of the campaign layer, the archive and the CLI (they need MPI and HDF5).
# tests/CMakeLists.txt has already done include(GoogleTest).

# (b) The archive read/write round trip: GoogleTest with its own main(), which
# initialises MPI (Archive::Create is collective, here over MPI_COMM_SELF).
add_executable(archive_tests
  ${CMAKE_CURRENT_SOURCE_DIR}/archive_bindings_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/archive_open_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/archive_roundtrip_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/archive_test_main.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/case_table_test.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/cli_units_test.cpp)
target_link_libraries(archive_tests PRIVATE vibrobed::campaign GTest::gtest)
target_compile_options(archive_tests PRIVATE ${VIBROBED_WARNINGS})
# The test reads and damages archives with raw HDF5 calls (to check the schema
# and the corrupt-file errors independently of the archive code); HDF5 is
# private to vibrobed_archive, so the test adds it itself.
# case_table is private to the campaign library; the case identity test reaches it on purpose.
# The column binding test reaches the archive's private schema table the same way.
target_include_directories(archive_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/campaign ${PROJECT_SOURCE_DIR}/src/archive)
target_link_libraries(archive_tests PRIVATE hdf5::hdf5)
# VIBROBED_MPI_TEST_ENV: tests/CMakeLists.txt.
gtest_discover_tests(archive_tests
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "archive")
# The MPI environment goes on the discovered tests by a CTest include file read
# after the discovery's: gtest_discover_tests(PROPERTIES ENVIRONMENT list) keeps
# only the list's first element (CMake 3.25 flattens PROPERTIES into one list).
# archive_tests_TESTS is the discovery's list of test names.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/archive_tests_env.cmake
     "set_tests_properties(\${archive_tests_TESTS} PROPERTIES ENVIRONMENT [==[${VIBROBED_MPI_TEST_ENV}]==])\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/archive_tests_env.cmake)

# (a) The CLI and the MPI campaign runner end to end, with real mpirun: pytest
# over this directory (Debian's python has h5py, numpy and pytest).
add_test(NAME campaign_integration
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(campaign_integration PROPERTIES
  LABELS "campaign"
  TIMEOUT 900
  ENVIRONMENT "VIBROBED=$<TARGET_FILE:vibrobed>;VIBROBED_SOURCE_DIR=${PROJECT_SOURCE_DIR};${VIBROBED_MPI_TEST_ENV}")
