# libFuzzer harnesses: every fuzz/fuzz_<name>.cpp becomes the program
# fuzz_<name>, with its seed corpus in fuzz/corpus/<name>/.
file(GLOB _fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${_fuzzers})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE autosculpt)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()

# The journal reader lives in the viewer's logic (viewer/journal.cpp), which
# this build does not make: the harness compiles it in.
if(TARGET fuzz_journal_reader)
  target_sources(fuzz_journal_reader PRIVATE ${PROJECT_SOURCE_DIR}/viewer/journal.cpp)
  target_include_directories(fuzz_journal_reader PRIVATE ${PROJECT_SOURCE_DIR}/viewer)
  target_link_libraries(fuzz_journal_reader PRIVATE nlohmann_json::nlohmann_json)
endif()
