# Runs one example as a test: PROGRAM with ARGS (separated by "@@"; the token
# @WORK_DIR@ stands for WORK_DIR, created empty first) must exit with EXIT
# (default 0), and its output (standard output, then standard error) must
# match every regular expression in EXPECT (separated by "@@").
cmake_minimum_required(VERSION 3.16)  # CMP0053: "@WORK_DIR@" below is literal text
string(REPLACE "@@" ";" ARGS "${ARGS}")
string(REPLACE "@@" ";" EXPECT "${EXPECT}")
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
string(REPLACE "@WORK_DIR@" "${WORK_DIR}" ARGS "${ARGS}")
execute_process(COMMAND ${PROGRAM} ${ARGS} WORKING_DIRECTORY ${WORK_DIR}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT DEFINED EXIT OR EXIT STREQUAL "")
  set(EXIT 0)
endif()
if(NOT rc STREQUAL EXIT)
  message(FATAL_ERROR "${PROGRAM} exited with ${rc}, expected ${EXIT}")
endif()
foreach(re IN LISTS EXPECT)
  if(NOT "${out}${err}" MATCHES "${re}")
    message(FATAL_ERROR "the output has no line matching: ${re}")
  endif()
endforeach()
