include(GoogleTest)

# The MPI settings of tools/env.sh, for every test that starts mpirun (tests/app,
# tests/reliability, tests/tools): Open MPI refuses to run as root without them,
# 3 ranks on 2 cores need oversubscription, and the rest keep it to loopback.
set(VIBROBED_MPI_TEST_ENV
    OMPI_ALLOW_RUN_AS_ROOT=1
    OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    OMPI_MCA_rmaps_base_oversubscribe=1
    OMPI_MCA_btl=self,vader,tcp
    OMPI_MCA_btl_tcp_if_include=lo
    OMPI_MCA_oob_tcp_if_include=lo
    OMPI_MCA_pml=ob1
    VIBROBED_PYTHON=${Python3_EXECUTABLE})  # the tests' Python (top CMakeLists.txt), for the scripts they start

add_subdirectory(core)
add_subdirectory(bench)  # benchmarks and studies (Google Benchmark): measured, never timed as tests
add_subdirectory(scene)
add_subdirectory(fuzz)
if(NOT VIBROBED_CORE_ONLY)
  add_subdirectory(app)
endif()
if(NOT VIBROBED_CORE_ONLY)
  add_subdirectory(tools)
  add_subdirectory(reliability)
  # Campaigns through a real single-node Slurm: sbatch, signal, requeue, chain, rerun.
  add_test(NAME slurm_campaign COMMAND bash ${PROJECT_SOURCE_DIR}/tests/slurm/test_slurm_campaign.sh $<TARGET_FILE:vibrobed>)
  set_tests_properties(slurm_campaign PROPERTIES LABELS "slurm" TIMEOUT 600 RUN_SERIAL TRUE
                       ENVIRONMENT "VIBROBED_PYTHON=${Python3_EXECUTABLE}")
  # The same job scripts on a real three-node cluster (network namespaces): MPI across the
  # nodes, locks across nodes, a node killed mid-campaign and resumed. Exit 77: no namespaces here.
  add_test(NAME slurm_multinode COMMAND bash ${PROJECT_SOURCE_DIR}/tests/slurm/test_slurm_multinode.sh $<TARGET_FILE:vibrobed>)
  set_tests_properties(slurm_multinode PROPERTIES LABELS "slurm" TIMEOUT 600 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
                       ENVIRONMENT "VIBROBED_PYTHON=${Python3_EXECUTABLE}")
endif()

add_subdirectory(lint)  # clang-tidy over src/ (ctest -L lint)

# The core must stay free of MPI and HDF5 (style rule 1).
add_test(NAME core_includes_no_mpi_or_hdf5
         COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_core_includes.cmake)

# The 4- and 8-lane kernel objects, compiled with -mavx2 / -mavx512f, must not
# define a weak (shared inline) function: the linker could keep that copy for
# every caller, and a CPU without the instruction set would then crash.
find_program(VIBROBED_NM NAMES nm gcc-nm)
if(VIBROBED_NM)
  add_test(NAME core_lane_objects_self_contained
           COMMAND ${CMAKE_COMMAND} -DNM=${VIBROBED_NM} "-DOBJECTS=$<TARGET_OBJECTS:vibrobed_core>"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_lane_objects.cmake)
  set_tests_properties(core_lane_objects_self_contained PROPERTIES LABELS "core")
endif()

# A real single-node Slurm (munge, slurmctld, slurmd) started and stopped by the test itself.
add_test(NAME slurm_harness COMMAND bash ${PROJECT_SOURCE_DIR}/tests/slurm/test_slurm_harness.sh)
set_tests_properties(slurm_harness PROPERTIES LABELS "slurm" TIMEOUT 600 RUN_SERIAL TRUE)

# Long physics checks: ctest -L long (about 2 minutes on 2 cores each).
if(NOT VIBROBED_CORE_ONLY)
  add_test(NAME long.physics_regression
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/physics/regression.py $<TARGET_FILE:vibrobed>
                   ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/physics-regression)
  set_tests_properties(long.physics_regression PROPERTIES LABELS "long" TIMEOUT 1800 RUN_SERIAL TRUE)
endif()

# Installation: what `cmake --install` puts in a prefix (and that the installed
# executable, man page and bash completion work), and a downstream project that
# find_package()s the installed vibrobed and links vibrobed::core (tests/downstream).
# Not in sanitizer builds: a downstream link would need the sanitizer runtime.
if(NOT VIBROBED_CORE_ONLY AND NOT VIBROBED_SANITIZE)
  include(GNUInstallDirs)
  foreach(_mode tree downstream)
    set(_name install_tree)
    if(_mode STREQUAL "downstream")
      set(_name downstream_find_package)
    endif()
    add_test(NAME ${_name}
             COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
                     -DWORK=${CMAKE_CURRENT_BINARY_DIR}/${_name} -DMODE=${_mode}
                     -DBINDIR=${CMAKE_INSTALL_BINDIR} -DMANDIR=${CMAKE_INSTALL_MANDIR} -DDATADIR=${CMAKE_INSTALL_DATADIR}
                     -DINCLUDEDIR=${CMAKE_INSTALL_INCLUDEDIR} -DLIBDIR=${CMAKE_INSTALL_LIBDIR}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/downstream/check_install.cmake)
    set_tests_properties(${_name} PROPERTIES LABELS "install" TIMEOUT 600)
  endforeach()
endif()
