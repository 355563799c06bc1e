# The Python figure and report tools, run on small archives made by real runs.
add_test(NAME archive_tools
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(archive_tools PROPERTIES LABELS "tools" TIMEOUT 900 PROCESSORS 2
  ENVIRONMENT "VIBROBED=$<TARGET_FILE:vibrobed>;MPLBACKEND=Agg;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1;OMPI_MCA_btl=self,vader,tcp;OMPI_MCA_btl_tcp_if_include=lo;OMPI_MCA_oob_tcp_if_include=lo;OMPI_MCA_pml=ob1")
