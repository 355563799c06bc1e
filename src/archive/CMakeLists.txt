# The parallel HDF5 archive. Owns HDF5; used by the campaign layer and the CLI.
file(GLOB VIBROBED_ARCHIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vibrobed_archive STATIC ${VIBROBED_ARCHIVE_SOURCES})
target_include_directories(vibrobed_archive PUBLIC ${PROJECT_SOURCE_DIR}/include ${HDF5_INCLUDE_DIRS})
target_compile_definitions(vibrobed_archive PUBLIC ${HDF5_DEFINITIONS})
target_link_libraries(vibrobed_archive PUBLIC vibrobed_core ${HDF5_C_LIBRARIES} MPI::MPI_C)
