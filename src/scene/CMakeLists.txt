# Scene and campaign text files -> definition structs. Text parsing lives here, never in the core.
find_package(tomlplusplus REQUIRED)
file(GLOB VIBROBED_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(vibrobed_scene STATIC ${VIBROBED_SCENE_SOURCES})
target_include_directories(vibrobed_scene PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(vibrobed_scene PUBLIC vibrobed_core PRIVATE tomlplusplus::tomlplusplus fmt::fmt)
