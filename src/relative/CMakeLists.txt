# uwb::relative: classical MDS, SMACOF, Procrustes, flip removal, WAY, the swarm's distributed
# majorization (docs/relative.md). Floors: core, model, solve, filter (DESIGN.md); it needs
# core only today and links uwb::solve as the floor below it.
file(GLOB UWB_RELATIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
uwb_module(NAME relative SOURCES ${UWB_RELATIVE_SOURCES} DEPS uwb::solve)
# UWB_UNITY_LIBS: smacof.cpp shares a file-local name with a neighbour and compiles alone.
set_source_files_properties(smacof.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
