# autosculpt-viewer: GLFW + OpenGL 3.3 core + Dear ImGui over libautosculpt.
# Skipped (with a message) when GLFW, Dear ImGui or OpenGL are missing. Tablet
# pressure (X11 XInput2) is examples/tablet/ (AUTOSCULPT_BUILD_TABLET_EXAMPLE).
find_package(glfw3 3.3 QUIET)
find_package(OpenGL QUIET COMPONENTS OpenGL)
find_package(PkgConfig QUIET)
find_package(Threads REQUIRED)
if(PkgConfig_FOUND)
  pkg_check_modules(IMGUI QUIET IMPORTED_TARGET imgui)
  pkg_check_modules(STB QUIET IMPORTED_TARGET stb)
endif()
if(NOT glfw3_FOUND OR NOT OPENGL_FOUND OR NOT IMGUI_FOUND OR NOT STB_FOUND)
  message(STATUS "autosculpt-viewer: skipped (needs libglfw3-dev, libimgui-dev, libgl-dev, libstb-dev: scripts/install-deps.sh)")
  return()
endif()
find_path(IMGUI_BACKENDS_DIR backends/imgui_impl_glfw.h HINTS ${IMGUI_INCLUDE_DIRS} REQUIRED)

# The logic without a display: camera math, scripts, pen input, ribbons, the
# command line. Unit-tested by test_viewer. (The editing decisions are the
# library's: include/autosculpt/editing/.)
add_library(autosculpt_viewer_logic STATIC
  camera.cpp script_player.cpp stroke_ribbons.cpp tablet_input.cpp viewer_options.cpp)
add_library(autosculpt::viewer ALIAS autosculpt_viewer_logic)
target_include_directories(autosculpt_viewer_logic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(autosculpt_viewer_logic
  PUBLIC autosculpt Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json)
target_compile_options(autosculpt_viewer_logic PRIVATE ${AUTOSCULPT_WARNINGS})

# The application (window, drawing, panels, input mapping): linked by the
# viewer's main and by examples/tablet's, which adds a PressureSource.
add_library(autosculpt_viewer_app STATIC app.cpp dump_hints.cpp renderer.cpp mesh_buffers.cpp ui_panels.cpp)
target_include_directories(autosculpt_viewer_app PRIVATE ${IMGUI_BACKENDS_DIR})
target_link_libraries(autosculpt_viewer_app
  PUBLIC autosculpt_viewer_logic glfw OpenGL::GL
  PRIVATE PkgConfig::IMGUI PkgConfig::STB nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_options(autosculpt_viewer_app PRIVATE ${AUTOSCULPT_WARNINGS})

add_executable(autosculpt-viewer main.cpp)
set_target_properties(autosculpt-viewer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(autosculpt-viewer PRIVATE autosculpt_viewer_app)
target_compile_options(autosculpt-viewer PRIVATE ${AUTOSCULPT_WARNINGS})
install(TARGETS autosculpt-viewer RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(AUTOSCULPT_BUILD_TESTS)
  set(_vt ${PROJECT_SOURCE_DIR}/tests/viewer)
  # Without a display: the logic.
  add_executable(test_viewer ${_vt}/camera.cpp ${_vt}/script_player.cpp ${_vt}/tablet_input.cpp
                 ${_vt}/viewer_options.cpp)
  target_link_libraries(test_viewer PRIVATE autosculpt_viewer_logic autosculpt_test_main nlohmann_json::nlohmann_json)
  target_compile_options(test_viewer PRIVATE ${AUTOSCULPT_WARNINGS})
  target_compile_definitions(test_viewer PRIVATE AUTOSCULPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  catch_discover_tests(test_viewer TEST_PREFIX "viewer: "
    PROPERTIES ENVIRONMENT "AUTOSCULPT_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp")

  # The kill -9 soak (tests/viewer/soak.cpp): a short run in ctest, the long
  # one by scripts/soak.sh.
  add_executable(viewer_soak ${_vt}/soak.cpp)
  target_link_libraries(viewer_soak PRIVATE autosculpt_viewer_logic nlohmann_json::nlohmann_json)
  target_compile_options(viewer_soak PRIVATE ${AUTOSCULPT_WARNINGS})
  set_target_properties(viewer_soak PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  add_test(NAME "viewer soak: short"
    COMMAND viewer_soak ${CMAKE_CURRENT_BINARY_DIR}/tmp-soak --ops 200 --kills 5 --seed 7 --frames 8)
  # COST: started first (166 s under TSan, the suite's longest; ctest has no timings in a fresh build).
  set_tests_properties("viewer soak: short" PROPERTIES TIMEOUT 600 COST 1000)

  # In a real X server (Xvfb, Mesa llvmpipe): pixels, scripts, kill -9 recovery.
  add_executable(test_viewer_display ${_vt}/display.cpp)
  target_link_libraries(test_viewer_display PRIVATE autosculpt autosculpt_viewer_logic autosculpt_test_main
                        PkgConfig::STB nlohmann_json::nlohmann_json)
  target_compile_options(test_viewer_display PRIVATE ${AUTOSCULPT_WARNINGS})
  target_compile_definitions(test_viewer_display PRIVATE
    AUTOSCULPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    AUTOSCULPT_VIEWER="$<TARGET_FILE:autosculpt-viewer>")
  add_dependencies(test_viewer_display autosculpt-viewer)
  find_program(XVFB_RUN xvfb-run)
  foreach(_case shape scale hints select files onion recovery bad_input tablet gui manipulation interpolation within propagation clone push inbetweens dyntopo dialogs camera_mouse)
    if(XVFB_RUN)
      add_test(NAME "viewer display: ${_case}"
        COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x1024x24" $<TARGET_FILE:test_viewer_display> "[${_case}]")
    else()
      add_test(NAME "viewer display: ${_case}"
        COMMAND ${CMAKE_COMMAND} -E echo "xvfb-run is missing: run scripts/install-deps.sh")
      set_tests_properties("viewer display: ${_case}" PROPERTIES WILL_FAIL ON)
    endif()
    set_tests_properties("viewer display: ${_case}" PROPERTIES TIMEOUT 300
      ENVIRONMENT "AUTOSCULPT_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp-display-${_case}")
  endforeach()
  set_tests_properties("viewer display: dialogs" "viewer display: dyntopo" PROPERTIES COST 50)
endif()
