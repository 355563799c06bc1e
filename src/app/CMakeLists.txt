find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
add_executable(vibrobed
  bed_status.cpp
  json_summary.cpp
  main.cpp
  run_command.cpp
  status_command.cpp
  verify_command.cpp)
add_executable(vibrobed::vibrobed ALIAS vibrobed)
target_include_directories(vibrobed PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(vibrobed PRIVATE ${VIBROBED_WARNINGS})
# toml++: run --out checks that each --set value is a TOML value before storing it in a campaign.
target_link_libraries(vibrobed PRIVATE vibrobed::campaign CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json
                      spdlog::spdlog tomlplusplus::tomlplusplus)
target_compile_definitions(vibrobed PRIVATE VIBROBED_VERSION="${PROJECT_VERSION}"
                                            VIBROBED_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

# The man page (help2man over `vibrobed --help`, with every subcommand's help
# as a section) and the bash completion, both generated from the built
# executable's CLI11 help so that they list exactly its subcommands and options.
include(GNUInstallDirs)
find_program(HELP2MAN_EXECUTABLE help2man)
set(VIBROBED_MAN_PAGE ${CMAKE_CURRENT_BINARY_DIR}/vibrobed.1)
set(VIBROBED_COMPLETION ${CMAKE_CURRENT_BINARY_DIR}/vibrobed.bash)
add_custom_command(
  OUTPUT ${VIBROBED_MAN_PAGE} ${VIBROBED_COMPLETION}
  COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:vibrobed> -DVERSION=${PROJECT_VERSION}
          -DHELP2MAN=${HELP2MAN_EXECUTABLE} -DMAN=${VIBROBED_MAN_PAGE} -DCOMPLETION=${VIBROBED_COMPLETION}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/generate_docs.cmake
  DEPENDS vibrobed ${CMAKE_CURRENT_SOURCE_DIR}/generate_docs.cmake
  COMMENT "Man page and bash completion of vibrobed")
add_custom_target(vibrobed_docs ALL DEPENDS ${VIBROBED_MAN_PAGE} ${VIBROBED_COMPLETION})
install(TARGETS vibrobed RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${VIBROBED_MAN_PAGE} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES ${VIBROBED_COMPLETION} DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions
        RENAME vibrobed)
