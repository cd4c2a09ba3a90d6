find_package(Catch2 2.13 REQUIRED)
include(Catch)

# One test program per area, mirroring include/autosculpt/<area>/; each source
# file in tests/<area>/ tests the header of the same name.
add_library(autosculpt_test_main STATIC test_main.cpp)
target_link_libraries(autosculpt_test_main PUBLIC Catch2::Catch2)

set(AUTOSCULPT_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)
foreach(area core mesh io predict similarity sculpt autocomplete editing cli)
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/*.cpp)
  if(_tests)
    set(_t test_${area})
    add_executable(${_t} ${_tests})
    target_link_libraries(${_t} PRIVATE autosculpt autosculpt_test_main nlohmann_json::nlohmann_json Ceres::ceres)
    target_include_directories(${_t} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
    target_compile_options(${_t} PRIVATE ${AUTOSCULPT_WARNINGS})
    target_compile_definitions(${_t} PRIVATE
      AUTOSCULPT_TEST_DATA_DIR="${AUTOSCULPT_TEST_DATA_DIR}"
      AUTOSCULPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      AUTOSCULPT_CLI="$<TARGET_FILE:autosculpt_cli>")
    if(area STREQUAL "cli")
      add_dependencies(${_t} autosculpt_cli)
    endif()
    catch_discover_tests(${_t} TEST_PREFIX "${area}: "
      PROPERTIES ENVIRONMENT "AUTOSCULPT_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
  endif()
endforeach()

# The repository's copy of the session format (installed with the headers)
# says the same as the contract others depend on, where that is checked out.
if(EXISTS ${PROJECT_SOURCE_DIR}/../shared/spec/session-format.md)
  add_test(NAME session_format_spec_copy
    COMMAND ${CMAKE_COMMAND} -E compare_files
      ${PROJECT_SOURCE_DIR}/../shared/spec/session-format.md ${PROJECT_SOURCE_DIR}/docs/session-format.md)
endif()

# The header-only parts with nothing but the include folder and Eigen.
get_target_property(_eigen_dirs Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
list(GET _eigen_dirs 0 _eigen_dir)
add_test(NAME header_only_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/header_only
    -DCXX=${CMAKE_CXX_COMPILER} -DEIGEN_DIR=${_eigen_dir}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/header_only/run.cmake)
set_tests_properties(header_only_consumer PROPERTIES TIMEOUT 600)

# The consumer project builds against an install of this tree.
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
    -DCXX=${CMAKE_CXX_COMPILER} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    -DSANITIZE=${AUTOSCULPT_SANITIZE}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.cmake)
set_tests_properties(install_consumer
  PROPERTIES TIMEOUT 600)

# The AVX2 build of the dense factorisation shares no inline code with the
# rest of the library (tests/predict/dense_cholesky_symbols.cmake).
if(CMAKE_NM)
  add_test(NAME dense_cholesky_avx2_symbols
    COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<JOIN:$<TARGET_OBJECTS:autosculpt>,|>"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/predict/dense_cholesky_symbols.cmake)
endif()
