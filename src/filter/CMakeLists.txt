# uwb::filter: Kalman, extended Kalman and particle filters, innovation gating (docs/filters.md).
# Floors: core, model, solve (DESIGN.md); solve for range_track.hpp's start fix.
file(GLOB UWB_FILTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
uwb_module(NAME filter SOURCES ${UWB_FILTER_SOURCES} DEPS uwb::model uwb::solve)
