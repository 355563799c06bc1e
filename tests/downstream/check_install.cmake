# ctest install_tree and downstream_find_package (tests/CMakeLists.txt):
#   cmake -DBUILD=<build tree> -DSOURCE=<source tree> -DWORK=<scratch dir> -DMODE=tree|downstream
#         -DBINDIR=bin -DMANDIR=share/man -DDATADIR=share -DINCLUDEDIR=include -DLIBDIR=lib -P check_install.cmake
# Installs BUILD into WORK/prefix with `cmake --install`, then
#   tree:       checks what is installed (executable, man page, completion,
#               scenes and campaigns, docs, headers, library, CMake package)
#               and that the installed executable, man page and completion work;
#   downstream: configures, builds and runs tests/downstream against the prefix.
cmake_minimum_required(VERSION 3.25)
set(prefix ${WORK}/prefix)
file(REMOVE_RECURSE ${WORK})
file(MAKE_DIRECTORY ${WORK})

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "${what} failed (${code}):\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run("cmake --install" ${CMAKE_COMMAND} --install ${BUILD} --prefix ${prefix})

if(MODE STREQUAL "tree")
  # The project's GNUInstallDirs directories (passed by tests/CMakeLists.txt).
  foreach(dir BINDIR MANDIR DATADIR INCLUDEDIR LIBDIR)
    set(CMAKE_INSTALL_${dir} ${${dir}})
  endforeach()
  set(expected
      ${CMAKE_INSTALL_BINDIR}/vibrobed
      ${CMAKE_INSTALL_MANDIR}/man1/vibrobed.1
      ${CMAKE_INSTALL_DATADIR}/bash-completion/completions/vibrobed
      ${CMAKE_INSTALL_DATADIR}/vibrobed/campaigns/quick.toml
      ${CMAKE_INSTALL_DATADIR}/vibrobed/campaigns/maeno1995.toml
      ${CMAKE_INSTALL_DATADIR}/vibrobed/campaigns/scenes/maeno1995.toml
      ${CMAKE_INSTALL_DATADIR}/doc/vibrobed/README.md
      ${CMAKE_INSTALL_DATADIR}/doc/vibrobed/LICENSE
      ${CMAKE_INSTALL_DATADIR}/doc/vibrobed/CITATION.cff
      ${CMAKE_INSTALL_DATADIR}/doc/vibrobed/MODEL.md
      ${CMAKE_INSTALL_DATADIR}/doc/vibrobed/SCENES.md
      ${CMAKE_INSTALL_INCLUDEDIR}/vibrobed/core/world.hpp
      ${CMAKE_INSTALL_LIBDIR}/libvibrobed_core.a
      ${CMAKE_INSTALL_LIBDIR}/cmake/vibrobed/vibrobedConfig.cmake
      ${CMAKE_INSTALL_LIBDIR}/cmake/vibrobed/vibrobedConfigVersion.cmake
      ${CMAKE_INSTALL_LIBDIR}/cmake/vibrobed/vibrobedTargets.cmake)
  foreach(f IN LISTS expected)
    if(NOT EXISTS ${prefix}/${f})
      message(FATAL_ERROR "not installed: ${f}")
    endif()
  endforeach()
  # The core's headers only: no MPI or HDF5 header reaches a C++ user of vibrobed::core.
  file(GLOB_RECURSE headers RELATIVE ${prefix}/${CMAKE_INSTALL_INCLUDEDIR} ${prefix}/${CMAKE_INSTALL_INCLUDEDIR}/*)
  foreach(h IN LISTS headers)
    if(NOT h MATCHES "^vibrobed/core/")
      message(FATAL_ERROR "installed header outside vibrobed/core: ${h}")
    endif()
  endforeach()
  file(READ ${prefix}/${CMAKE_INSTALL_LIBDIR}/cmake/vibrobed/vibrobedTargets.cmake targets)
  string(FIND "${targets}" "${SOURCE}" source_path_at)
  if(NOT targets MATCHES "add_library\\(vibrobed::core STATIC IMPORTED\\)" OR NOT source_path_at EQUAL -1)
    message(FATAL_ERROR "vibrobedTargets.cmake must import vibrobed::core without source-tree paths:\n${targets}")
  endif()
  # The installed executable runs from the prefix.
  run("installed vibrobed --help" ${prefix}/${CMAKE_INSTALL_BINDIR}/vibrobed --help)
  if(NOT last_output MATCHES "sweep")
    message(FATAL_ERROR "installed vibrobed --help lists no sweep:\n${last_output}")
  endif()
  # The man page: help2man's (or the fallback's) header, every subcommand with its options.
  file(READ ${prefix}/${CMAKE_INSTALL_MANDIR}/man1/vibrobed.1 man)
  foreach(pattern "\\.TH VIBROBED \"?1" "\\.SH NAME" "\\.SS sweep" "\\.SS rerun" "progress(\\\\)?-interval" "EXIT STATUS")
    if(NOT man MATCHES "${pattern}")
      message(FATAL_ERROR "the man page lacks '${pattern}'")
    endif()
  endforeach()
  find_program(MAN_PROGRAM man)
  if(MAN_PROGRAM)
    run("man -l" ${CMAKE_COMMAND} -E env MANWIDTH=100 ${MAN_PROGRAM} -l ${prefix}/${CMAKE_INSTALL_MANDIR}/man1/vibrobed.1)
    if(NOT last_output MATCHES "vibrobed - a vibrated bed")
      message(FATAL_ERROR "man cannot render the page:\n${last_output}")
    endif()
  endif()
  # The completion: subcommands, then the chosen subcommand's own options.
  set(completion ${prefix}/${CMAKE_INSTALL_DATADIR}/bash-completion/completions/vibrobed)
  set(probe "source '${completion}'
complete_words() { COMP_WORDS=(\"$@\"); COMP_CWORD=$((\${#COMP_WORDS[@]} - 1)); _vibrobed; echo \"\${COMPREPLY[*]}\"; }
complete_words vibrobed sw
complete_words vibrobed re
complete_words vibrobed rerun --w
complete_words vibrobed sweep --
complete -p vibrobed")
  file(WRITE ${WORK}/completion_probe.sh "${probe}\n")  # a file: the probe's semicolons would split a CMake argument
  run("bash completion" bash ${WORK}/completion_probe.sh)
  string(REPLACE "\n" ";" got "${last_output}")
  list(GET got 0 sw)
  list(GET got 1 re)
  list(GET got 2 where)
  list(GET got 3 sweep_options)
  list(GET got 4 registered)
  if(NOT sw STREQUAL "sweep" OR NOT re STREQUAL "resume rerun" OR NOT where STREQUAL "--where"
     OR NOT sweep_options MATCHES "--out" OR sweep_options MATCHES "--where" OR NOT registered MATCHES "_vibrobed vibrobed")
    message(FATAL_ERROR "bash completion gave:\n${last_output}")
  endif()
elseif(MODE STREQUAL "downstream")
  set(build ${WORK}/downstream-build)
  run("configure tests/downstream" ${CMAKE_COMMAND} -S ${SOURCE}/tests/downstream -B ${build} -G Ninja
      -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
  run("build tests/downstream" ${CMAKE_COMMAND} --build ${build})
  run("ctest of tests/downstream" ${CMAKE_CTEST_COMMAND} --test-dir ${build} --output-on-failure)
  run("falling_grain" ${build}/falling_grain)
  message(STATUS "${last_output}")
else()
  message(FATAL_ERROR "MODE must be tree or downstream")
endif()
