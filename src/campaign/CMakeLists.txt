# The campaign layer: MPI scheduling, signals, case tables. Owns MPI.
file(GLOB VIBROBED_CAMPAIGN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vibrobed_campaign STATIC ${VIBROBED_CAMPAIGN_SOURCES})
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
target_link_libraries(vibrobed_campaign PUBLIC vibrobed_archive vibrobed_scene vibrobed_core
                      Boost::mpi Boost::serialization MPI::MPI_CXX)
# HDF5 is private to vibrobed_archive; build_info.cpp alone asks it its version
# (for the archive's provenance), so only that file sees the HDF5 headers.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/build_info.cpp PROPERTIES
                            INCLUDE_DIRECTORIES "${HDF5_INCLUDE_DIRS}" COMPILE_OPTIONS "${HDF5_DEFINITIONS}")
target_link_libraries(vibrobed_campaign PRIVATE ${HDF5_C_LIBRARIES})
