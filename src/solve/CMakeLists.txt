file(GLOB UWB_SOLVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
uwb_module(NAME solve SOURCES ${UWB_SOLVE_SOURCES} DEPS uwb::model)
# UWB_UNITY_LIBS: robust_tdoa.cpp shares a file-local name with a neighbour and compiles alone.
set_source_files_properties(robust_tdoa.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
