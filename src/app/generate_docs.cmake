# Writes the man page (MAN) and the bash completion (COMPLETION) of the
# vibrobed executable EXE from its CLI11 help: `EXE --help` lists the
# subcommands, `EXE SUB --help` each one's options. The man page is help2man's
# (HELP2MAN) with the subcommands' help as an extra section; without help2man
# an equivalent page is written here. Run by src/app/CMakeLists.txt:
#   cmake -DEXE=... -DVERSION=... -DHELP2MAN=... -DMAN=... -DCOMPLETION=... -P generate_docs.cmake
cmake_minimum_required(VERSION 3.25)
get_filename_component(exe_dir ${EXE} DIRECTORY)
get_filename_component(exe_name ${EXE} NAME)
set(work ${MAN}.d)
file(MAKE_DIRECTORY ${work})
# Run by name from PATH so that the help says "vibrobed", not the build path.
# The help needs no MPI; the root-run settings only keep Open MPI quiet if it starts.
set(run_env PATH=${exe_dir}:$ENV{PATH} OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1)

function(help out_var)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env ${run_env} ${exe_name} ${ARGN} --help
                  OUTPUT_VARIABLE text ERROR_VARIABLE err RESULT_VARIABLE code)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "'${exe_name} ${ARGN} --help' failed (${code}): ${err}")
  endif()
  set(${out_var} "${text}" PARENT_SCOPE)
endfunction()

# Option names (--long and -s) in the "Options:" block of a CLI11 help text.
function(options_of text out_var)
  set(found "")
  string(REPLACE "\n" ";" lines "${text}")
  set(in_options FALSE)
  foreach(line IN LISTS lines)
    if(line MATCHES "^[A-Za-z].*:$")
      set(in_options FALSE)
      if(line STREQUAL "Options:")
        set(in_options TRUE)
      endif()
    elseif(in_options AND line MATCHES "^  +(-[^ ]+)")
      string(REGEX REPLACE "^  +([^ ]+).*" "\\1" names "${line}")
      string(REPLACE "," ";" names "${names}")
      foreach(n IN LISTS names)
        string(REGEX REPLACE "[=\\[].*" "" n "${n}")
        list(APPEND found ${n})
      endforeach()
    endif()
  endforeach()
  set(${out_var} "${found}" PARENT_SCOPE)
endfunction()

help(main_help)
# Subcommands: the indented first words of the "Subcommands:" block.
set(subcommands "")
string(REPLACE "\n" ";" lines "${main_help}")
set(in_subcommands FALSE)
foreach(line IN LISTS lines)
  if(line MATCHES "^[A-Za-z].*:$")
    set(in_subcommands FALSE)
    if(line STREQUAL "Subcommands:")
      set(in_subcommands TRUE)
    endif()
  elseif(in_subcommands AND line MATCHES "^  +([a-z][a-z0-9_-]*)")
    list(APPEND subcommands ${CMAKE_MATCH_1})
  endif()
endforeach()
if(NOT subcommands)
  message(FATAL_ERROR "no subcommands found in '${exe_name} --help':\n${main_help}")
endif()
options_of("${main_help}" main_options)

# The bash completion: subcommands first, then the chosen subcommand's options,
# file names for everything else (complete -o default).
set(cases "")
set(sections "")
foreach(sub IN LISTS subcommands)
  help(sub_help ${sub})
  options_of("${sub_help}" sub_options)
  list(JOIN sub_options " " sub_words)
  string(APPEND cases "    ${sub}) words=\"${sub_words}\" ;;\n")
  # roff-safe copy of the help text for the man page
  string(REPLACE "\\" "\\e" roff "${sub_help}")
  string(REGEX REPLACE "(^|\n)([.'])" "\\1\\\\&\\2" roff "${roff}")
  string(APPEND sections ".SS ${sub}\n.nf\n${roff}.fi\n")
endforeach()
list(JOIN subcommands " " sub_list)
list(JOIN main_options " " main_words)
file(WRITE ${COMPLETION} "# bash completion of vibrobed ${VERSION}, generated from its --help (src/app/generate_docs.cmake)
_vibrobed() {
  local cur=\${COMP_WORDS[COMP_CWORD]} sub='' words i
  for ((i = 1; i < COMP_CWORD; i++)); do
    case \${COMP_WORDS[i]} in -*) ;; *) sub=\${COMP_WORDS[i]}; break ;; esac
  done
  if [[ -z \$sub ]]; then
    words=\"${sub_list} ${main_words}\"
  else
    case \$sub in
${cases}    *) words='' ;;
    esac
    [[ \$cur == -* ]] || words=''
  fi
  COMPREPLY=(\$(compgen -W \"\$words\" -- \"\$cur\"))
}
complete -o default -F _vibrobed vibrobed
")

set(name "a vibrated bed of composite grains with a tube (Maeno 1995): MPI campaigns of a DEM model")
file(WRITE ${work}/include.h2m "[SUBCOMMANDS]
Each subcommand has its own options; \\fBvibrobed\\fR \\fISUBCOMMAND\\fR \\fB\\-\\-help\\fR prints them:
${sections}
[EXIT STATUS]
0 done; 2 bad input (nothing was changed); 3 the single case of \\fBrun\\fR failed;
4 the campaign completed with failed cases; 75 interrupted by SIGTERM/SIGUSR1 and resumable.
[FILES]
The scenes and campaigns are installed under \\fIshare/vibrobed/campaigns\\fR of the
installation prefix, the documentation under \\fIshare/doc/vibrobed\\fR.
[SEE ALSO]
\\fBmpirun\\fR(1), \\fBvibrobed-report\\fR and \\fBvibrobed-plot\\fR of the Python package (tools/).
")
if(HELP2MAN)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env ${run_env}
                          ${HELP2MAN} --no-info --section=1 --name=${name} --version-string=${VERSION}
                          --include=${work}/include.h2m --output=${MAN} ${exe_name}
                  RESULT_VARIABLE code ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "help2man failed (${code}): ${err}")
  endif()
else()  # the same content without help2man
  string(TIMESTAMP month "%B %Y" UTC)
  string(REPLACE "\\" "\\e" roff "${main_help}")
  file(READ ${work}/include.h2m extra)
  string(REGEX REPLACE "\\[([A-Z ]+)\\]\n" ".SH \\1\n" extra "${extra}")
  file(WRITE ${MAN} ".TH VIBROBED 1 \"${month}\" \"vibrobed ${VERSION}\" \"User Commands\"
.SH NAME
vibrobed \\- ${name}
.SH DESCRIPTION
.nf
${roff}.fi
${extra}")
endif()
