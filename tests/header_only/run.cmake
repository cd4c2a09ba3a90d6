# The header-only consumer: compiles tests/header_only/*.cpp with nothing but
# the include folder and Eigen (no library, no other dependency), runs it and
# checks its output.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
file(GLOB sources ${SOURCE_DIR}/tests/header_only/*.cpp)
execute_process(COMMAND ${CXX} -std=c++17 -O1 -Wall -Wextra -Werror
                  -I${SOURCE_DIR}/include -I${EIGEN_DIR} ${sources} -o ${WORK_DIR}/header_only
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "compiling the header-only parts without the library failed:\n${err}")
endif()
execute_process(COMMAND ${WORK_DIR}/header_only RESULT_VARIABLE rc OUTPUT_VARIABLE out)
message("${out}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the header-only consumer exited with ${rc}")
endif()
if(NOT out MATCHES "0 failure\\(s\\)")
  message(FATAL_ERROR "the header-only consumer did not report its checks")
endif()
