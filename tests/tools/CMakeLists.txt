# The Python figure and report tools, run on small archives made by real runs.
add_test(NAME archive_tools
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(archive_tools PROPERTIES LABELS "tools" TIMEOUT 900 PROCESSORS 2
  ENVIRONMENT "VIBROBED=$<TARGET_FILE:vibrobed>;MPLBACKEND=Agg;${VIBROBED_MPI_TEST_ENV}")
