# Fails when an object built for a wider instruction set (kernels_lanes4/8,
# src/core/CMakeLists.txt) defines a weak symbol (nm types W, V, u): such a
# copy of an inline function may be the one the linker keeps for the portable
# callers too. Arguments: NM, OBJECTS (the core's object files, ;-separated).
set(checked 0)
set(bad "")
foreach(obj ${OBJECTS})
  if(NOT obj MATCHES "kernels_lanes[48]")
    continue()
  endif()
  execute_process(COMMAND ${NM} -C --defined-only ${obj} OUTPUT_VARIABLE out RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} failed on ${obj}")
  endif()
  string(REGEX MATCHALL "[^\n]* [WVu] [^\n]*" weak "${out}")
  if(weak)
    list(APPEND bad "${obj}:\n${weak}")
  endif()
  math(EXPR checked "${checked} + 1")
endforeach()
if(bad)
  message(FATAL_ERROR "wide-lane objects define weak symbols:\n${bad}")
endif()
message(STATUS "checked ${checked} wide-lane objects: no weak symbols")
