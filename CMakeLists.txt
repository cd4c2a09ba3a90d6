cmake_minimum_required(VERSION 3.16...3.25)
project(autosculpt VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------- options
set(_top OFF)
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(_top ON)
endif()
option(AUTOSCULPT_BUILD_TESTS      "Build the Catch2 test suite"            ${_top})
option(AUTOSCULPT_BUILD_EXAMPLES   "Build the examples"                     ${_top})
option(AUTOSCULPT_BUILD_BENCHMARKS "Build the Google Benchmark programs"    ${_top})
option(AUTOSCULPT_BUILD_VIEWER     "Build the GLFW + Dear ImGui viewer"     ${_top})
option(AUTOSCULPT_BUILD_TABLET_EXAMPLE "Build examples/tablet (XInput2 pressure for the viewer; needs libXi)" OFF)
option(AUTOSCULPT_BUILD_FUZZERS    "Build libFuzzer harnesses (clang only)" OFF)
option(AUTOSCULPT_SANITIZE         "Build everything with ASan + UBSan"     OFF)
option(AUTOSCULPT_TSAN             "Build everything with ThreadSanitizer"  OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Before any target uses CMAKE_INSTALL_INCLUDEDIR & co.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

if(AUTOSCULPT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(AUTOSCULPT_TSAN)
  if(AUTOSCULPT_SANITIZE)
    message(FATAL_ERROR "AUTOSCULPT_TSAN and AUTOSCULPT_SANITIZE cannot be combined")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(AUTOSCULPT_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "AUTOSCULPT_BUILD_FUZZERS needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---------------------------------------------------------------- dependencies
# Ceres' config wants the Eigen it was built with: find Eigen first.
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(nanoflann REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)

# ---------------------------------------------------------------- library
set(AUTOSCULPT_AREAS core mesh io predict similarity sculpt autocomplete editing)
set(AUTOSCULPT_SOURCES)
foreach(area ${AUTOSCULPT_AREAS})
  file(GLOB _src CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${area}/*.cpp)
  # The header-only parts' implementations (include/autosculpt/config.h),
  # compiled once here for the static library.
  file(GLOB _hdr_src CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/autosculpt/${area}/*.cpp)
  list(APPEND AUTOSCULPT_SOURCES ${_src} ${_hdr_src})
endforeach()

add_library(autosculpt ${AUTOSCULPT_SOURCES})
add_library(autosculpt::autosculpt ALIAS autosculpt)
# The deformation solver's dense factorisation also built for AVX2 + FMA, used
# when the processor has them (src/predict/dense_cholesky.h); the rest of the
# library stays at the baseline instruction set.
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag("-mavx2 -mfma" AUTOSCULPT_HAVE_AVX2_FLAGS)
if(AUTOSCULPT_HAVE_AVX2_FLAGS AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64|i.86)$")
  # -fno-exceptions: Eigen then reports a failed allocation through the
  # library's operator new instead of constructing std::bad_alloc inline here
  # (inline code this file must not share; tests/predict/dense_cholesky_symbols.cmake).
  set_source_files_properties(${PROJECT_SOURCE_DIR}/src/predict/dense_cholesky_avx2.cpp
                              PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-fno-exceptions")
endif()
target_include_directories(autosculpt
  PUBLIC  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src ${TINYGLTF_INCLUDE_DIR})
target_compile_features(autosculpt PUBLIC cxx_std_17)
# Users of the library get the header-only parts' definitions from it, not inline.
target_compile_definitions(autosculpt PUBLIC AUTOSCULPT_STATIC_LIBRARY)
# Eigen is part of the public interface (Vec3 in every type); Ceres, nanoflann,
# tinygltf and nlohmann-json stay private to src/.
target_link_libraries(autosculpt
  PUBLIC  Eigen3::Eigen
  PRIVATE Ceres::ceres nanoflann::nanoflann nlohmann_json::nlohmann_json)
set(AUTOSCULPT_WARNINGS -Wall -Wextra)
target_compile_options(autosculpt PRIVATE ${AUTOSCULPT_WARNINGS})
# The keyframe mesh cache keys on the library version (src/sculpt/frame_cache.cpp).
target_compile_definitions(autosculpt PRIVATE AUTOSCULPT_VERSION_STRING="${PROJECT_VERSION}")
set_target_properties(autosculpt PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION 0)

# The header-only parts alone: the include folder and Eigen, nothing to link
# (include/autosculpt/config.h lists what they are).
add_library(autosculpt_headers INTERFACE)
add_library(autosculpt::headers ALIAS autosculpt_headers)
set_target_properties(autosculpt_headers PROPERTIES EXPORT_NAME headers)
target_include_directories(autosculpt_headers
  INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(autosculpt_headers INTERFACE cxx_std_17)
target_link_libraries(autosculpt_headers INTERFACE Eigen3::Eigen)

# ---------------------------------------------------------------- command-line tool
file(GLOB AUTOSCULPT_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/cli/*.cpp)
add_executable(autosculpt_cli ${AUTOSCULPT_CLI_SOURCES})
set_target_properties(autosculpt_cli PROPERTIES OUTPUT_NAME autosculpt
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(autosculpt_cli PRIVATE autosculpt nlohmann_json::nlohmann_json)
target_include_directories(autosculpt_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_options(autosculpt_cli PRIVATE ${AUTOSCULPT_WARNINGS})

# ---------------------------------------------------------------- install
install(TARGETS autosculpt autosculpt_headers EXPORT autosculptTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS autosculpt_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/autosculpt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The file format the headers refer to, beside them.
install(FILES docs/session-format.md DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/autosculpt)
install(EXPORT autosculptTargets NAMESPACE autosculpt::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/autosculpt)
configure_package_config_file(cmake/autosculptConfig.cmake.in
  ${PROJECT_BINARY_DIR}/autosculptConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/autosculpt)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/autosculptConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/autosculptConfig.cmake
              ${PROJECT_BINARY_DIR}/autosculptConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/autosculpt)

# ---------------------------------------------------------------- the rest
if(AUTOSCULPT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(AUTOSCULPT_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(AUTOSCULPT_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(AUTOSCULPT_BUILD_VIEWER AND EXISTS ${PROJECT_SOURCE_DIR}/viewer/CMakeLists.txt)
  add_subdirectory(viewer)
endif()
if(AUTOSCULPT_BUILD_TABLET_EXAMPLE)
  add_subdirectory(examples/tablet)
endif()
if(AUTOSCULPT_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()

# ---------------------------------------------------------------- Python bindings
# python/: the pybind11 module, on by default when pybind11 and Python 3 are
# found (python/find_python.cmake says which interpreter and why).
include(${PROJECT_SOURCE_DIR}/python/find_python.cmake)
option(AUTOSCULPT_BUILD_PYTHON "Build the Python module autosculpt (pybind11)" ${AUTOSCULPT_PYTHON_FOUND})
if(AUTOSCULPT_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# blender/: the Blender add-on, laid out in build/blender/addons, and its test
# (runs Blender under xvfb-run; skipped with a message when either is absent).
option(AUTOSCULPT_BUILD_BLENDER_TESTS "Build the Blender add-on and its test (needs the Python module)" ${AUTOSCULPT_BUILD_PYTHON})
if(AUTOSCULPT_BUILD_PYTHON AND AUTOSCULPT_BUILD_BLENDER_TESTS)
  add_subdirectory(blender)
endif()
