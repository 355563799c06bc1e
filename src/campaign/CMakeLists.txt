# The campaign layer: MPI scheduling, signals, case tables. Owns MPI.
add_library(vibrobed_campaign STATIC
  adaptive.cpp
  adaptive_rounds.cpp
  archive_lock.cpp
  axis_text.cpp
  build_info.cpp
  campaign_plan.cpp
  case_table.cpp
  dry_run.cpp
  execution.cpp
  extend.cpp
  open_archive.cpp
  output_path.cpp
  progress.cpp
  rerun_overrides.cpp
  runner.cpp
  signals.cpp
  test_pause.cpp
  where_filter.cpp)
add_library(vibrobed::campaign ALIAS vibrobed_campaign)
target_compile_options(vibrobed_campaign PRIVATE ${VIBROBED_WARNINGS})
target_include_directories(vibrobed_campaign PUBLIC ${PROJECT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
execute_process(COMMAND git diff --quiet HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
                RESULT_VARIABLE VIBROBED_GIT_DIRTY_RESULT ERROR_QUIET)
if(VIBROBED_GIT_DIRTY_RESULT EQUAL 0)
  set(VIBROBED_GIT_DIRTY 0)
else()
  set(VIBROBED_GIT_DIRTY 1)
endif()
target_compile_definitions(vibrobed_campaign PRIVATE VIBROBED_GIT_COMMIT="${VIBROBED_GIT_COMMIT}"
                                                     VIBROBED_GIT_DIRTY=${VIBROBED_GIT_DIRTY})
target_link_libraries(vibrobed_campaign PUBLIC vibrobed::archive vibrobed::scene vibrobed::core
                      Boost::mpi Boost::serialization MPI::MPI_CXX)
# HDF5 is private to vibrobed_archive; build_info.cpp alone asks it its version
# (for the archive's provenance), so only that file sees the HDF5 headers.
set_source_files_properties(build_info.cpp PROPERTIES
  INCLUDE_DIRECTORIES "$<TARGET_PROPERTY:hdf5::hdf5,INTERFACE_INCLUDE_DIRECTORIES>"
  COMPILE_DEFINITIONS "$<TARGET_PROPERTY:hdf5::hdf5,INTERFACE_COMPILE_DEFINITIONS>")
target_link_libraries(vibrobed_campaign PRIVATE hdf5::hdf5)
