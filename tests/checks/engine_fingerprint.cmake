# Checks scripts/engine-fingerprint.cmake, whose hash keys the stage cache:
# the same files and settings give the same fingerprint whatever the order
# they are listed in and wherever the tree lies; a changed byte in one file, a
# changed setting or one more file each give another; an unchanged fingerprint
# leaves the header untouched (nothing recompiles). Run by ctest as `cmake -P`
# with SOURCE_DIR and WORK_DIR set.
set(script ${SOURCE_DIR}/scripts/engine-fingerprint.cmake)
set(problems "")
file(REMOVE_RECURSE ${WORK_DIR})
foreach(tree first second)
  file(WRITE ${WORK_DIR}/${tree}/dem/a.cpp "int a = 1;\n")
  file(WRITE ${WORK_DIR}/${tree}/mesh/b.hpp "int b();\n")
endforeach()

# The fingerprint of the listed files under settings, into the named variable.
function(fingerprint result settings)
  set(header ${WORK_DIR}/header.hpp)
  file(REMOVE ${header})
  list(JOIN ARGN "|" sources)
  execute_process(COMMAND ${CMAKE_COMMAND} -DOUTPUT=${header} -DSOURCES=${sources} -DBUILD_SETTINGS=${settings} -P ${script}
                  RESULT_VARIABLE status ERROR_VARIABLE errors)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "engine-fingerprint.cmake failed: ${errors}")
  endif()
  file(STRINGS ${header} line REGEX "^#define TALUS_ENGINE_FINGERPRINT \"[0-9a-f]+\"$")
  string(REGEX REPLACE ".*\"([0-9a-f]+)\".*" "\\1" digits "${line}")
  string(LENGTH "${digits}" length)
  if(NOT length EQUAL 64)
    message(FATAL_ERROR "the header holds no 64-digit fingerprint: '${line}'")
  endif()
  set(${result} ${digits} PARENT_SCOPE)
endfunction()

function(expect_same description left right)
  if(NOT left STREQUAL right)
    set(problems "${problems}\n  ${description}: ${left} against ${right}" PARENT_SCOPE)
  endif()
endfunction()
function(expect_different description left right)
  if(left STREQUAL right)
    set(problems "${problems}\n  ${description}: both ${left}" PARENT_SCOPE)
  endif()
endfunction()

set(first_files ${WORK_DIR}/first/dem/a.cpp ${WORK_DIR}/first/mesh/b.hpp)
fingerprint(reference "gcc 12 -O3" ${first_files})
fingerprint(reordered "gcc 12 -O3" ${WORK_DIR}/first/mesh/b.hpp ${WORK_DIR}/first/dem/a.cpp)
expect_same("the files listed in another order" "${reference}" "${reordered}")
fingerprint(moved "gcc 12 -O3" ${WORK_DIR}/second/dem/a.cpp ${WORK_DIR}/second/mesh/b.hpp)
expect_same("the same tree in another folder" "${reference}" "${moved}")
fingerprint(other_settings "gcc 12 -O2" ${first_files})
expect_different("other build settings" "${reference}" "${other_settings}")
file(WRITE ${WORK_DIR}/extra.cpp "\n")
fingerprint(more_files "gcc 12 -O3" ${first_files} ${WORK_DIR}/extra.cpp)
expect_different("one more file" "${reference}" "${more_files}")
file(WRITE ${WORK_DIR}/first/dem/a.cpp "int a = 2;\n")
fingerprint(edited "gcc 12 -O3" ${first_files})
expect_different("one byte changed in one file" "${reference}" "${edited}")

# An unchanged fingerprint does not rewrite the header: its modification time
# (in whole seconds) stays as the first run left it.
set(header ${WORK_DIR}/kept.hpp)
list(JOIN first_files "|" sources)
set(command ${CMAKE_COMMAND} -DOUTPUT=${header} -DSOURCES=${sources} "-DBUILD_SETTINGS=gcc 12 -O3" -P ${script})
execute_process(COMMAND ${command})
file(TIMESTAMP ${header} written "%s")
execute_process(COMMAND ${CMAKE_COMMAND} -E sleep 1.1)
execute_process(COMMAND ${command})
file(TIMESTAMP ${header} after_second_run "%s")
if(NOT written STREQUAL after_second_run)
  set(problems "${problems}\n  an unchanged fingerprint rewrote the header (modified at ${written}, then ${after_second_run})")
endif()

file(REMOVE_RECURSE ${WORK_DIR})
if(problems)
  message(FATAL_ERROR "engine fingerprint:${problems}")
endif()
