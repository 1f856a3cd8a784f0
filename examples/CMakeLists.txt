# Examples: one short program per topic (STYLE.md habit 12); UWB_BUILD_EXAMPLES.
add_executable(uwb_example_ekf_range_tracking ekf_range_tracking.cpp)
target_link_libraries(uwb_example_ekf_range_tracking PRIVATE uwb::filter)
uwb_target_defaults(uwb_example_ekf_range_tracking)
# Each example runs as a test, so none rots.
if(UWB_BUILD_TESTS)
  add_test(NAME example_ekf_range_tracking COMMAND uwb_example_ekf_range_tracking)
  set_tests_properties(example_ekf_range_tracking PROPERTIES LABELS examples)
endif()
