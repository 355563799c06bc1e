# A downstream project: uses the DEM core of an INSTALLED vibrobed through
# find_package, as a C++ user's own code would. tests/downstream/check_install.cmake
# installs the build tree into a temporary prefix, configures this project with
# CMAKE_PREFIX_PATH=<prefix>, builds it and runs its test.
cmake_minimum_required(VERSION 3.25)
project(vibrobed_downstream LANGUAGES CXX)

find_package(vibrobed 0.1 REQUIRED)
if(NOT TARGET vibrobed::core)
  message(FATAL_ERROR "find_package(vibrobed) did not define vibrobed::core")
endif()

add_executable(falling_grain falling_grain.cpp)
target_link_libraries(falling_grain PRIVATE vibrobed::core)  # headers, C++20 and the library come with it

enable_testing()
add_test(NAME falling_grain COMMAND falling_grain)
