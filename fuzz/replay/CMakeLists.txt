# Replays each io fuzz target's seed corpus (../corpus/<target>/) in the normal build, with any
# compiler: the target's source plus ../replay_main.cpp as an ordinary executable, one ctest
# per target (fuzz_corpus_<target>, label io). Included from tests/CMakeLists.txt.
foreach(t io_jsonl_line io_csv io_site)
  add_executable(fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/../fuzz_${t}.cpp
                                  ${CMAKE_CURRENT_SOURCE_DIR}/../replay_main.cpp)
  target_link_libraries(fuzz_replay_${t} PRIVATE uwb::io)
  uwb_target_defaults(fuzz_replay_${t})
  add_test(NAME fuzz_corpus_${t}
           COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/../corpus/${t})
  set_tests_properties(fuzz_corpus_${t} PROPERTIES LABELS io)
endforeach()
