# The serial DEM core. It must not see MPI or HDF5: no such include directory
# or library is given to this target, and tests/CMakeLists.txt checks the sources.
file(GLOB VIBROBED_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/measure/*.cpp)
add_library(vibrobed_core STATIC ${VIBROBED_CORE_SOURCES})
target_include_directories(vibrobed_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_options(vibrobed_core PRIVATE -O3)

# Installed and exported as vibrobed::core (find_package(vibrobed), top
# CMakeLists.txt) with its public headers: the build tree's include directory
# above is for this tree only, the installed one is <prefix>/include.
include(GNUInstallDirs)
set_property(TARGET vibrobed_core PROPERTY INTERFACE_INCLUDE_DIRECTORIES
             $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(vibrobed_core PUBLIC cxx_std_20)
set_target_properties(vibrobed_core PROPERTIES EXPORT_NAME core)
install(TARGETS vibrobed_core EXPORT vibrobedTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/include/vibrobed/core DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/vibrobed)
