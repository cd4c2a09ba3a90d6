# blender/: the Blender add-on (autosculpt_addon) and its end-to-end test.
# The target autosculpt_blender_addon lays the add-on out in
# ${PROJECT_BINARY_DIR}/blender/addons/autosculpt_addon exactly as the zip has it
# (the compiled module in lib/), so Blender loads it from the build folder.
set(_addon_src ${CMAKE_CURRENT_SOURCE_DIR}/autosculpt_addon)
set(_addon_dir ${PROJECT_BINARY_DIR}/blender/addons/autosculpt_addon)
file(GLOB _addon_py CONFIGURE_DEPENDS ${_addon_src}/*.py)
add_custom_target(autosculpt_blender_addon ALL
  COMMAND ${CMAKE_COMMAND} -E make_directory ${_addon_dir}/lib
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_addon_py} ${_addon_dir}
  COMMAND ${CMAKE_COMMAND} -E copy_if_different $<TARGET_FILE:autosculpt_python> ${_addon_dir}/lib
  COMMAND ${CMAKE_COMMAND} -E copy_if_different ${PROJECT_SOURCE_DIR}/python/autosculpt.pyi ${_addon_dir}/lib
  DEPENDS autosculpt_python ${_addon_py}
  COMMENT "Blender add-on in ${_addon_dir}")

if(AUTOSCULPT_BUILD_TESTS)
  find_program(AUTOSCULPT_BLENDER blender)
  find_program(AUTOSCULPT_XVFB_RUN xvfb-run)
  if(AUTOSCULPT_BLENDER AND AUTOSCULPT_XVFB_RUN)
    add_test(NAME blender_addon
      COMMAND ${AUTOSCULPT_XVFB_RUN} -a -s "-screen 0 800x600x24"
              ${AUTOSCULPT_BLENDER} --factory-startup --enable-event-simulate
              --python ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_addon.py --
              --addons ${PROJECT_BINARY_DIR}/blender/addons --cli $<TARGET_FILE:autosculpt_cli>
              --out ${CMAKE_CURRENT_BINARY_DIR}/test_out
              --screenshot ${CMAKE_CURRENT_BINARY_DIR}/test_out/blender-hints.png)
    # dyntopo: the same set-up, strokes that change the topology
    add_test(NAME blender_addon_dyntopo
      COMMAND ${AUTOSCULPT_XVFB_RUN} -a -s "-screen 0 800x600x24"
              ${AUTOSCULPT_BLENDER} --factory-startup --enable-event-simulate
              --python ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_addon.py --
              --addons ${PROJECT_BINARY_DIR}/blender/addons --cli $<TARGET_FILE:autosculpt_cli>
              --out ${CMAKE_CURRENT_BINARY_DIR}/test_out_dyntopo --scenario dyntopo)
    # hint jobs while Python switches modes: a Python worker thread crashed Blender 3.4.1 here
    add_test(NAME blender_addon_threads
      COMMAND ${AUTOSCULPT_XVFB_RUN} -a -s "-screen 0 800x600x24"
              ${AUTOSCULPT_BLENDER} --factory-startup
              --python ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_threads.py --
              --addons ${PROJECT_BINARY_DIR}/blender/addons
              --session ${PROJECT_SOURCE_DIR}/examples/sessions/demo.autosculpt.json --seconds 20)
    # scripts/build-blender-addon.sh --install into a throwaway user folder, then enabled from there
    add_test(NAME blender_addon_install
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_install.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  else()
    add_test(NAME blender_addon
      COMMAND sh -c "echo 'blender_addon: SKIPPED: blender or xvfb-run not found (scripts/install-deps.sh installs both)'; exit 77")
    add_test(NAME blender_addon_install
      COMMAND sh -c "echo 'blender_addon_install: SKIPPED: blender or xvfb-run not found'; exit 77")
    add_test(NAME blender_addon_dyntopo
      COMMAND sh -c "echo 'blender_addon_dyntopo: SKIPPED: blender or xvfb-run not found'; exit 77")
    add_test(NAME blender_addon_threads
      COMMAND sh -c "echo 'blender_addon_threads: SKIPPED: blender or xvfb-run not found'; exit 77")
    set_tests_properties(blender_addon blender_addon_install blender_addon_dyntopo blender_addon_threads
      PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  set_tests_properties(blender_addon PROPERTIES TIMEOUT 180 LABELS "blender;python")
  set_tests_properties(blender_addon_install PROPERTIES TIMEOUT 60 LABELS "blender;python")
  set_tests_properties(blender_addon_dyntopo PROPERTIES TIMEOUT 90 LABELS "blender;python")
  set_tests_properties(blender_addon_threads PROPERTIES TIMEOUT 90 LABELS "blender;python")
  # The longest tests start first (ctest orders by COST when a fresh build has no timings).
  set_tests_properties(blender_addon blender_addon_dyntopo blender_addon_threads PROPERTIES COST 100)
endif()
