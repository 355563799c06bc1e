cmake_minimum_required(VERSION 3.25)
project(vibrobed VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VIBROBED_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(VIBROBED_CORE_ONLY "Build only the serial core, its tests and benchmarks (no MPI/HDF5)" OFF)
option(VIBROBED_NATIVE "Tune for the build machine (-march=native)" OFF)
option(VIBROBED_BUILD_TESTS "Build the tests and benchmarks (needs GoogleTest and Google Benchmark)" ON)
option(VIBROBED_FUZZ "Build the libFuzzer targets (clang only; implies sanitizers)" OFF)

# Warnings are per target (target_compile_options(... PRIVATE ${VIBROBED_WARNINGS})
# on each of ours), so that they never reach third-party code or a consumer of
# vibrobed::core. Optimisation is the build type's (Release: -O3), nowhere else.
set(VIBROBED_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(VIBROBED_NATIVE)
  add_compile_options(-march=native)
endif()
if(VIBROBED_FUZZ)
  set(VIBROBED_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(VIBROBED_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(fmt REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
if(VIBROBED_BUILD_TESTS)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  enable_testing()
  # The tests' Python (pytest over the CLI, the archive reader): the first
  # python3 on PATH that has the test modules (a pyenv or venv python without
  # them is passed over), unless -DPython3_EXECUTABLE=... names one.
  function(vibrobed_python_has_test_modules result candidate)
    execute_process(COMMAND ${candidate} -c "import h5py, numpy, pytest" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
    if(NOT rc EQUAL 0)
      set(${result} FALSE PARENT_SCOPE)
    endif()
  endfunction()
  if(NOT VIBROBED_CORE_ONLY)  # the core-only tests are C++ alone
    if(NOT Python3_EXECUTABLE)
      find_program(VIBROBED_TEST_PYTHON NAMES python3 NAMES_PER_DIR VALIDATOR vibrobed_python_has_test_modules)
      if(VIBROBED_TEST_PYTHON)
        set(Python3_EXECUTABLE ${VIBROBED_TEST_PYTHON})
      endif()
    endif()
    find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter)
  endif()
endif()

add_subdirectory(src/core)
add_subdirectory(src/scene)
if(VIBROBED_BUILD_TESTS)
  add_subdirectory(src/testing)  # vibrobed::testing: scenes in code for the tests and benchmarks
endif()
if(NOT VIBROBED_CORE_ONLY)
  find_package(MPI REQUIRED COMPONENTS C CXX)
  find_package(Boost 1.74 REQUIRED COMPONENTS mpi serialization)
  set(HDF5_PREFER_PARALLEL TRUE)
  find_package(HDF5 REQUIRED COMPONENTS C)
  if(NOT HDF5_IS_PARALLEL)
    message(FATAL_ERROR "vibrobed needs parallel HDF5 (Debian: libhdf5-openmpi-dev)")
  endif()
  add_subdirectory(src/archive)
  add_subdirectory(src/campaign)
  add_subdirectory(src/app)
endif()
if(VIBROBED_BUILD_TESTS)
  add_subdirectory(tests)
endif()

# Installation (GNUInstallDirs): the executable, man page and bash completion
# (src/app/CMakeLists.txt), the core library and headers (src/core), the scenes
# and campaigns, the docs, and a CMake package: find_package(vibrobed) gives
# vibrobed::core. Try it: cmake --install build --prefix /tmp/vb (tests/downstream).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(VIBROBED_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/vibrobed)
install(EXPORT vibrobedTargets NAMESPACE vibrobed:: DESTINATION ${VIBROBED_CMAKE_DIR})
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/vibrobedConfig.cmake
     "# vibrobed ${PROJECT_VERSION}: the serial DEM core as vibrobed::core (no MPI or HDF5).\n"
     "include(\${CMAKE_CURRENT_LIST_DIR}/vibrobedTargets.cmake)\n")
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vibrobedConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vibrobedConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/vibrobedConfigVersion.cmake
        DESTINATION ${VIBROBED_CMAKE_DIR})
install(DIRECTORY campaigns/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vibrobed/campaigns)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md LICENSE CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR})
