# Tests of the campaign layer, the archive and the CLI (they need MPI and HDF5).
# tests/CMakeLists.txt has already done include(GoogleTest).

# (b) The archive read/write round trip: GoogleTest with its own main(), which
# initialises MPI (Archive::Create is collective, here over MPI_COMM_SELF).
add_executable(archive_tests ${CMAKE_CURRENT_SOURCE_DIR}/archive_roundtrip_test.cpp)
target_link_libraries(archive_tests PRIVATE vibrobed_campaign GTest::gtest)
# The MPI settings of tools/env.sh: Open MPI refuses to run as root without them,
# 3 ranks on 2 cores need oversubscription, and the rest keep it to loopback.
set(VIBROBED_MPI_TEST_ENV
    OMPI_ALLOW_RUN_AS_ROOT=1
    OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    OMPI_MCA_rmaps_base_oversubscribe=1
    OMPI_MCA_btl=self,vader,tcp
    OMPI_MCA_btl_tcp_if_include=lo
    OMPI_MCA_oob_tcp_if_include=lo
    OMPI_MCA_pml=ob1)
gtest_discover_tests(archive_tests
  DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS "archive" ENVIRONMENT "${VIBROBED_MPI_TEST_ENV}")

# (a) The CLI and the MPI campaign runner end to end, with real mpirun: pytest
# over this directory (Debian's python has h5py, numpy and pytest).
add_test(NAME campaign_integration
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(campaign_integration PROPERTIES
  LABELS "campaign"
  TIMEOUT 900
  ENVIRONMENT "VIBROBED=$<TARGET_FILE:vibrobed>;VIBROBED_SOURCE_DIR=${PROJECT_SOURCE_DIR};${VIBROBED_MPI_TEST_ENV}")
