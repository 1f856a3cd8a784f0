find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(SQLite3 REQUIRED)   # the track store (Debian libsqlite3-dev)
file(GLOB UWB_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
uwb_module(NAME io SOURCES ${UWB_IO_SOURCES} DEPS uwb::core uwb::sim uwb::follow uwb::sync
           PRIVATE_DEPS nlohmann_json::nlohmann_json yaml-cpp SQLite::SQLite3)
# UWB_UNITY_LIBS: site.cpp shares a file-local name with a neighbour and compiles alone.
set_source_files_properties(site.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
