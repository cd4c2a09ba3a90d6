# Small programs that show the library's use; each examples/<name>.cpp is one.
file(GLOB _examples CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${_examples})
  get_filename_component(name ${src} NAME_WE)
  add_executable(example_${name} ${src})
  target_link_libraries(example_${name} PRIVATE autosculpt)
  target_compile_options(example_${name} PRIVATE ${AUTOSCULPT_WARNINGS})
  set_target_properties(example_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
endforeach()

# The teaching examples run as tests (run_example.cmake): each must exit with 0
# and print every line its EXPECT expressions describe (counts of hints and
# matches, properties the example checks), so a wrong count fails the test.
if(NOT AUTOSCULPT_BUILD_TESTS)
  return()
endif()
set(_sessions ${CMAKE_CURRENT_SOURCE_DIR}/sessions)
function(example_test name example)
  cmake_parse_arguments(T "" "EXIT" "ARGS;EXPECT" ${ARGN})
  string(REPLACE ";" "@@" _args "${T_ARGS}")
  string(REPLACE ";" "@@" _expect "${T_EXPECT}")
  add_test(NAME example_${name}
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:example_${example}> -DARGS=${_args} -DEXPECT=${_expect}
            -DEXIT=${T_EXIT} -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${name}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  set_tests_properties(example_${name} PROPERTIES TIMEOUT 300)
endfunction()

# demo: frame 4 re-brushes 3 of frame 0's 6 strokes; the other 3 are hinted.
example_test(predict_frame predict_frame ARGS ${_sessions}/demo.autosculpt.json 4
  EXPECT "frame 4 predicted from frame 0 with semi-causal" "\n3 matches\n" "\n3 hints\n"
         "stroke 8 re-brushes source stroke 1" "stroke 9 re-brushes source stroke 2"
         "stroke 10 re-brushes source stroke 5")
example_test(predict_frame_identity predict_frame ARGS ${_sessions}/demo.autosculpt.json 4 identity
  EXPECT "with identity" "\n[0-9]+ hints\n")
# A frame that is not in the session is an Error with the library's message.
example_test(predict_frame_missing predict_frame ARGS ${_sessions}/demo.autosculpt.json 7 EXIT 1
  EXPECT "error: frame 7 is not in the session")
# The matcher, stroke by stroke, pairs frame 4's strokes as the predictor does.
example_test(match_strokes match_strokes ARGS ${_sessions}/demo.autosculpt.json 4
  EXPECT "source frame 0: 6 strokes" "stroke 8 \\(clay, 8 samples\\): matches source stroke 1"
         "stroke 9 \\(clay, 8 samples\\): matches source stroke 2"
         "stroke 10 \\(drag, 10 samples\\): matches source stroke 5" "3 of 3 strokes matched")
# The host's loop: one hint fewer per stroke brushed, every hint within a radius of the truth.
example_test(host_loop host_loop
  EXPECT "after stroke 11: 3 hints" "after stroke 12: 2 hints" "after stroke 13: 1 hints"
         "after stroke 14: 0 hints" "6 of 6 hints within one brush radius of the truth")
example_test(sculpt_and_export sculpt_and_export ARGS @WORK_DIR@
  EXPECT "undo restored the mesh exactly: yes" "magic glTF, [1-9][0-9]* vertices and [1-9][0-9]* triangles read back, keyframe 0's: yes")
example_test(clone_and_interpolate clone_and_interpolate
  EXPECT "clone suggests 3 strokes" "accepted: 3 strokes added, 3 recorded with origin clone"
         "3 in-betweens, the horn grows monotonically towards keyframe 8 .*: yes")
