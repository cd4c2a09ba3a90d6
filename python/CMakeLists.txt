# The Python module `autosculpt` (pybind11), for scripts and host tools
# (Blender, Maya, Houdini). find_python.cmake (included by the top level)
# chose the interpreter. The module lands in ${PROJECT_BINARY_DIR}/python with
# its type stubs, so `PYTHONPATH=build/python python3 -c "import autosculpt"`.
if(NOT TARGET pybind11::module)
  find_package(Python3 3.8 COMPONENTS Interpreter Development.Module REQUIRED)
  find_package(pybind11 2.6 CONFIG REQUIRED)
endif()

# NO_EXTRAS: no link-time optimisation (a serial LTO link cost CI minutes for nothing measured).
pybind11_add_module(autosculpt_python NO_EXTRAS module.cpp autocomplete.cpp document.cpp hint_job.cpp)
set_target_properties(autosculpt_python PROPERTIES
  OUTPUT_NAME autosculpt
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(autosculpt_python PRIVATE autosculpt)
target_compile_options(autosculpt_python PRIVATE ${AUTOSCULPT_WARNINGS})
target_compile_definitions(autosculpt_python PRIVATE AUTOSCULPT_VERSION_STRING="${PROJECT_VERSION}")
# Editors complete from the stubs beside the module.
add_custom_command(TARGET autosculpt_python POST_BUILD
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/autosculpt.pyi
          ${PROJECT_BINARY_DIR}/python/autosculpt.pyi)

# pytest, run by ctest with the interpreter the module was built for.
if(AUTOSCULPT_BUILD_TESTS)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import pytest, numpy"
                  RESULT_VARIABLE _py_test_deps OUTPUT_QUIET ERROR_QUIET)
  if(_py_test_deps EQUAL 0)
    add_test(NAME python_bindings
      COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python_bindings PROPERTIES TIMEOUT 300
      ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;AUTOSCULPT_CLI=$<TARGET_FILE:autosculpt_cli>;AUTOSCULPT_SOURCE_DIR=${PROJECT_SOURCE_DIR};AUTOSCULPT_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")
  else()
    message(STATUS "autosculpt: the Python tests need pytest and numpy for ${Python3_EXECUTABLE}; not run")
  endif()
endif()
