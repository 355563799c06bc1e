# Scene and campaign text files -> definition structs. Text parsing lives here, never in the core.
find_package(tomlplusplus REQUIRED)
add_library(vibrobed_scene STATIC
  bounds_checks.cpp
  campaign_extension.cpp
  campaign_file.cpp
  case_scene.cpp
  cross_checks.cpp
  input_error.cpp
  scene_base.cpp
  scene_file.cpp
  scene_keys.cpp
  toml_limits.cpp
  toml_util.cpp)
add_library(vibrobed::scene ALIAS vibrobed_scene)
target_include_directories(vibrobed_scene PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_compile_options(vibrobed_scene PRIVATE ${VIBROBED_WARNINGS})
target_link_libraries(vibrobed_scene PUBLIC vibrobed::core PRIVATE tomlplusplus::tomlplusplus fmt::fmt)
