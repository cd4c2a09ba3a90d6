# examples/tablet: the viewer with X11 XInput2 tablet pressure, plugged in as
# a PressureSource (viewer/pressure_source.h). Built when
# AUTOSCULPT_BUILD_TABLET_EXAMPLE is on, the viewer is built and libXi is found.
if(NOT TARGET autosculpt_viewer_app)
  message(STATUS "examples/tablet: skipped (the viewer is not built)")
  return()
endif()
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(XI QUIET IMPORTED_TARGET xi x11)
endif()
if(NOT XI_FOUND)
  message(STATUS "examples/tablet: skipped (needs libxi-dev)")
  return()
endif()

add_library(autosculpt_tablet_xi2 STATIC tablet_xi2.cpp)
target_include_directories(autosculpt_tablet_xi2 PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(autosculpt_tablet_xi2 PUBLIC autosculpt_viewer_logic PkgConfig::XI)
target_compile_options(autosculpt_tablet_xi2 PRIVATE ${AUTOSCULPT_WARNINGS})

add_executable(autosculpt-viewer-tablet main.cpp)
set_target_properties(autosculpt-viewer-tablet PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(autosculpt-viewer-tablet PRIVATE autosculpt_viewer_app autosculpt_tablet_xi2)
target_compile_options(autosculpt-viewer-tablet PRIVATE ${AUTOSCULPT_WARNINGS})

if(AUTOSCULPT_BUILD_TESTS)
  add_executable(test_tablet tablet_test.cpp)
  target_link_libraries(test_tablet PRIVATE autosculpt_tablet_xi2 autosculpt_test_main)
  target_compile_options(test_tablet PRIVATE ${AUTOSCULPT_WARNINGS})
  # Valuator decoding needs no display; the XInput2 module and the viewer
  # built with it run in a real X server (Xvfb).
  add_test(NAME "tablet: valuators" COMMAND test_tablet "[valuators]")
  find_program(XVFB_RUN xvfb-run)
  if(XVFB_RUN)
    add_test(NAME "tablet: xi2"
      COMMAND ${XVFB_RUN} -a -s "-screen 0 640x480x24" $<TARGET_FILE:test_tablet> "[xi2]")
    set_tests_properties("tablet: xi2" PROPERTIES TIMEOUT 300)
    # The viewer with the tablet source still sculpts with the mouse (pressure 1).
    add_test(NAME "tablet: viewer runs"
      COMMAND ${XVFB_RUN} -a -s "-screen 0 640x480x24" $<TARGET_FILE:autosculpt-viewer-tablet>
        ${PROJECT_SOURCE_DIR}/examples/sessions/demo.autosculpt.json
        --screenshot ${CMAKE_CURRENT_BINARY_DIR}/tablet-viewer.png --size 160x120 --hide-ui)
    set_tests_properties("tablet: viewer runs" PROPERTIES TIMEOUT 300)
  endif()
endif()
