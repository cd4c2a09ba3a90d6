# What the Python module (python/) needs: Python 3 (interpreter and module
# headers) and pybind11. Sets AUTOSCULPT_PYTHON_FOUND, the default of
# AUTOSCULPT_BUILD_PYTHON.
#
# The interpreter is the system one, /usr/bin/python3, unless Python3_EXECUTABLE
# is given: Blender (Debian's 3.4) embeds the system Python 3.11, so a module
# built for it imports there, while a pyenv or virtualenv python3 earlier on
# PATH would give a module Blender cannot load.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the autosculpt module is built for")
endif()
set(AUTOSCULPT_PYTHON_FOUND OFF)
# A sanitized build's module would need the sanitizer runtime preloaded into Python.
if(NOT AUTOSCULPT_SANITIZE AND NOT AUTOSCULPT_TSAN AND NOT AUTOSCULPT_BUILD_FUZZERS)
  find_package(Python3 3.8 COMPONENTS Interpreter Development.Module QUIET)
  if(Python3_FOUND)
    # Found after Python3, pybind11 uses that interpreter (its FindPython mode).
    find_package(pybind11 2.6 CONFIG QUIET)
    if(pybind11_FOUND)
      set(AUTOSCULPT_PYTHON_FOUND ON)
    endif()
  endif()
endif()
