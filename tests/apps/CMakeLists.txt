# Command-line tests: run the built uwbkit on shipped examples and check outputs and exit codes.
file(GLOB _cli_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.sh)
foreach(t ${_cli_tests})
  get_filename_component(n ${t} NAME_WE)
  add_test(NAME cli_${n} COMMAND bash ${t} $<TARGET_FILE:uwbkit> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/${n})
  set_tests_properties(cli_${n} PROPERTIES LABELS apps)
endforeach()
