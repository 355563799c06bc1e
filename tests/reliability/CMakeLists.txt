# Reliability: bad input, broken archives, full disks, kill -9 chaos (docs/RELIABILITY.md).
# pytest over this directory with real mpirun (Debian's python has h5py, numpy and pytest).
# Added by tests/CMakeLists.txt inside if(NOT VIBROBED_CORE_ONLY).

set(VIBROBED_RELIABILITY_ENV
    "VIBROBED=$<TARGET_FILE:vibrobed>"
    "VIBROBED_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
    ${VIBROBED_MPI_TEST_ENV})  # tests/CMakeLists.txt

# Default suite: the bad-input corpus through the CLI, damaged/foreign/newer
# archives, full disk and unwritable directories, and a short chaos (3 kills).
# The archive side (issue 18: paths, special files, identity locks, refused
# commands, run --out replay, .partial, shapes and types, row checksums, the
# HDF5 structure fuzzer) is its own test, so that each stays within its timeout
# and -j2 runs them side by side.
set(VIBROBED_ARCHIVE_HARDENING_TESTS
    ${CMAKE_CURRENT_SOURCE_DIR}/test_hardening.py ${CMAKE_CURRENT_SOURCE_DIR}/test_h5_structure_fuzz.py
    ${CMAKE_CURRENT_SOURCE_DIR}/test_case_seed.py ${CMAKE_CURRENT_SOURCE_DIR}/test_checksum_upgrade.py)
# Refusals of a singleton (no mpirun) come before MPI_Init: its own short test.
set(VIBROBED_SINGLETON_TESTS ${CMAKE_CURRENT_SOURCE_DIR}/test_singleton_refusals.py)
set(VIBROBED_RELIABILITY_IGNORE "")
foreach(file ${VIBROBED_ARCHIVE_HARDENING_TESTS} ${VIBROBED_SINGLETON_TESTS})
  list(APPEND VIBROBED_RELIABILITY_IGNORE "--ignore=${file}")
endforeach()
add_test(NAME reliability
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider -m "not long" ${VIBROBED_RELIABILITY_IGNORE}
                 ${CMAKE_CURRENT_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(reliability PROPERTIES
  LABELS "reliability"
  TIMEOUT 900
  ENVIRONMENT "${VIBROBED_RELIABILITY_ENV}")

add_test(NAME reliability_archive
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider -m "not long" ${VIBROBED_ARCHIVE_HARDENING_TESTS}
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/archive)
set_tests_properties(reliability_archive PROPERTIES
  LABELS "reliability"
  TIMEOUT 1500
  ENVIRONMENT "${VIBROBED_RELIABILITY_ENV}")
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/archive)

add_test(NAME reliability_singleton
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${VIBROBED_SINGLETON_TESTS}
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(reliability_singleton PROPERTIES
  LABELS "reliability"
  TIMEOUT 300
  ENVIRONMENT "${VIBROBED_RELIABILITY_ENV}")

# ctest -L long: 20 kill -9 of the whole job (during creation, at random moments,
# during final aggregation), then one worker rank and rank 0 killed alone.
add_test(NAME long.chaos
         COMMAND ${Python3_EXECUTABLE} -m pytest -q -s -p no:cacheprovider -m long ${CMAKE_CURRENT_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(long.chaos PROPERTIES
  LABELS "long"
  TIMEOUT 1800
  RUN_SERIAL TRUE
  ENVIRONMENT "${VIBROBED_RELIABILITY_ENV}")
