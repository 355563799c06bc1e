# The parallel HDF5 archive. Owns HDF5; used by the campaign layer and the CLI.
# HDF5 is private: the public header (include/vibrobed/archive) exports only
# <mpi.h>, and a target that calls HDF5 itself adds hdf5::hdf5 explicitly.
add_library(vibrobed_archive STATIC
  aggregates.cpp
  archive.cpp
  archive_copy.cpp
  archive_create.cpp
  archive_read.cpp
  archive_write.cpp
  bed_columns.cpp
  bound_columns.cpp
  column_bindings.cpp
  column_storage.cpp
  h5_util.cpp
  row_checksum.cpp
  schema.cpp
  validate.cpp
  xdmf.cpp)
add_library(vibrobed::archive ALIAS vibrobed_archive)
target_include_directories(vibrobed_archive PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(vibrobed_archive PRIVATE ${VIBROBED_WARNINGS})
target_link_libraries(vibrobed_archive PUBLIC vibrobed::core MPI::MPI_C PRIVATE hdf5::hdf5)
