# Static checks (.clang-tidy: naming, include hygiene, bugprone, performance)
# over every source of src/, with this build's compile_commands.json; they must
# be clean. run-clang-tidy (Debian's clang-tidy package) runs two at a time.
# Once per source tree: not in the sanitizer build (tools/test.sh), whose
# flags would only repeat it.
if(NOT VIBROBED_SANITIZE)
  find_program(VIBROBED_CLANG_TIDY NAMES clang-tidy clang-tidy-14)
  find_program(VIBROBED_RUN_CLANG_TIDY NAMES run-clang-tidy run-clang-tidy-14)
  if(VIBROBED_CLANG_TIDY AND VIBROBED_RUN_CLANG_TIDY)
    add_test(NAME clang_tidy
             COMMAND ${VIBROBED_RUN_CLANG_TIDY} -quiet -j 2 -p ${CMAKE_BINARY_DIR}
                     -clang-tidy-binary ${VIBROBED_CLANG_TIDY} ${PROJECT_SOURCE_DIR}/src/)
    set_tests_properties(clang_tidy PROPERTIES LABELS "lint" TIMEOUT 900 PROCESSORS 2)
  else()
    message(STATUS "clang-tidy or run-clang-tidy not found: no lint test")
  endif()
endif()
