find_package(GTest REQUIRED)
include(GoogleTest)
foreach(mod core model solve filter relative sync follow swarm sim io)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${mod}/*_test.cpp)
  if(_src)
    uwb_test(NAME uwb_${mod}_tests SOURCES ${_src} DEPS uwb::${mod} uwb::solve LABELS ${mod})
  endif()
endforeach()
# UWB_UNITY_TESTS: these suites compile on their own, as each shares a file-local name (helper,
# constant, macro, using-directive) with a suite it would share a unity source with, or
# (allocation_test, fixed_test, fixed_tdoa_test) replaces operator new / delete to count
# allocations, with a file-wide diagnostic pragma, which must not reach the suites after it.
set_source_files_properties(
  filter/allocation_test.cpp filter/particle_test.cpp filter/motion_model_test.cpp
  follow/leader_fix_test.cpp io/miluv_test.cpp sim/clock_test.cpp sim/cir_test.cpp
  solve/robust_test.cpp solve/tdoa_test.cpp solve/fixed_test.cpp solve/fixed_tdoa_test.cpp
  solve/status_test.cpp
  PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# The sync suites drive the pipeline with simulated networks (tests may use higher floors).
if(TARGET uwb_sync_tests)
  target_link_libraries(uwb_sync_tests PRIVATE uwb::sim uwb::io)
endif()
# The Hanyang pipeline test runs the fixes through filter::FixTracker.
target_link_libraries(uwb_io_tests PRIVATE uwb::filter)
if(TARGET uwbkit)
  add_subdirectory(apps)
  add_subdirectory(golden)
endif()
# find_package(uwbkit) from an install tree, built by a separate consumer project.
add_test(NAME install_consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer_test.sh ${CMAKE_BINARY_DIR}
                 ${CMAKE_BINARY_DIR}/install-test)
set_tests_properties(install_consumer PROPERTIES LABELS install RUN_SERIAL TRUE)
add_subdirectory(${PROJECT_SOURCE_DIR}/fuzz/replay ${CMAKE_BINARY_DIR}/fuzz-replay)
# An installed uwbkit, its prefix moved elsewhere, runs the demo and every study (share/uwbkit).
if(TARGET uwbkit)
  add_test(NAME install_relocated
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/relocate_test.sh ${CMAKE_BINARY_DIR}
                   ${CMAKE_BINARY_DIR}/install-relocated)
  set_tests_properties(install_relocated PROPERTIES LABELS install RUN_SERIAL TRUE)
endif()
# The README's documentation table lists every page of docs/.
add_test(NAME docs_index
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/docs_index_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_index PROPERTIES LABELS docs)
