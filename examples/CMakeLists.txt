# Examples: one short program per topic (STYLE.md habit 12); UWB_BUILD_EXAMPLES.
add_executable(uwb_example_ekf_range_tracking ekf_range_tracking.cpp)
target_link_libraries(uwb_example_ekf_range_tracking PRIVATE uwb::filter)
uwb_target_defaults(uwb_example_ekf_range_tracking)
add_executable(uwb_example_relative_map relative_map.cpp)
target_link_libraries(uwb_example_relative_map PRIVATE uwb::relative)
uwb_target_defaults(uwb_example_relative_map)
# Each example runs as a test, so none rots.
if(UWB_BUILD_TESTS)
  foreach(ex ekf_range_tracking relative_map)
    add_test(NAME example_${ex} COMMAND uwb_example_${ex})
    set_tests_properties(example_${ex} PROPERTIES LABELS examples)
  endforeach()
endif()
