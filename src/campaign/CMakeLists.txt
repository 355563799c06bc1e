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
# The commit and dirty state for the archives' provenance, read at every build
# (git_revision.cmake), not once at configure time.
set(VIBROBED_REVISION_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/git_revision.hpp)
add_custom_target(vibrobed_git_revision
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${VIBROBED_REVISION_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/git_revision.cmake
  BYPRODUCTS ${VIBROBED_REVISION_HEADER}
  VERBATIM)
add_dependencies(vibrobed_campaign vibrobed_git_revision)
target_include_directories(vibrobed_campaign PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(vibrobed_campaign PUBLIC vibrobed::archive vibrobed::scene vibrobed::core
                      Boost::mpi Boost::serialization MPI::MPI_CXX)
# HDF5 is private to vibrobed_archive; build_info.cpp alone asks it its version
# (for the archive's provenance), so only that file sees the HDF5 headers.
set_source_files_properties(build_info.cpp PROPERTIES
  INCLUDE_DIRECTORIES "$<TARGET_PROPERTY:hdf5::hdf5,INTERFACE_INCLUDE_DIRECTORIES>"
  COMPILE_DEFINITIONS "$<TARGET_PROPERTY:hdf5::hdf5,INTERFACE_COMPILE_DEFINITIONS>")
target_link_libraries(vibrobed_campaign PRIVATE hdf5::hdf5)
