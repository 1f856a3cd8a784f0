# libFuzzer targets for the io readers, one per reader (UWB_BUILD_FUZZ=ON, clang only):
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DUWB_BUILD_FUZZ=ON -DUWB_BUILD_TESTS=OFF
#   make -C build-fuzz fuzz_io_jsonl_line fuzz_io_csv fuzz_io_site
#   build-fuzz/fuzz/fuzz_io_csv -max_total_time=600 corpus-work/ fuzz/corpus/io_csv/
# The libraries under test are instrumented for coverage too. The seed corpora in corpus/ are
# replayed by the normal build's fuzz_corpus_* tests (replay/CMakeLists.txt).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "UWB_BUILD_FUZZ needs clang: configure with CC=clang CXX=clang++")
endif()

set(UWB_FUZZ_SAN -fsanitize=address,undefined -fno-sanitize-recover=undefined
                 -fno-omit-frame-pointer)
foreach(lib uwb_core uwb_io)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link ${UWB_FUZZ_SAN})
  target_link_options(${lib} INTERFACE ${UWB_FUZZ_SAN})  # whoever links them needs the runtimes
endforeach()

foreach(t io_jsonl_line io_csv io_site)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE uwb::io)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer ${UWB_FUZZ_SAN})
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  uwb_target_defaults(fuzz_${t})
endforeach()
