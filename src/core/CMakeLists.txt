# The serial DEM core. It must not see MPI or HDF5: no such include directory
# or library is given to this target, and tests/CMakeLists.txt checks the sources.
file(GLOB VIBROBED_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/measure/*.cpp)
add_library(vibrobed_core STATIC ${VIBROBED_CORE_SOURCES})
target_include_directories(vibrobed_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_options(vibrobed_core PRIVATE -O3)
