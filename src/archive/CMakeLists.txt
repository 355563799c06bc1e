# The parallel HDF5 archive. Owns HDF5; used by the campaign layer and the CLI.
# HDF5 is private: the public header (include/vibrobed/archive) exports only
# <mpi.h>, and a target that calls HDF5 itself adds HDF5 explicitly.
file(GLOB VIBROBED_ARCHIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vibrobed_archive STATIC ${VIBROBED_ARCHIVE_SOURCES})
target_include_directories(vibrobed_archive PUBLIC ${PROJECT_SOURCE_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
target_compile_definitions(vibrobed_archive PRIVATE ${HDF5_DEFINITIONS})
target_link_libraries(vibrobed_archive PUBLIC vibrobed_core MPI::MPI_C PRIVATE ${HDF5_C_LIBRARIES})
