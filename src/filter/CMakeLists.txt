# uwb::filter: Kalman, extended Kalman and particle filters, innovation gating (docs/filters.md).
# Floors: core, model, solve (DESIGN.md); today it needs core and model only.
file(GLOB UWB_FILTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
uwb_module(NAME filter SOURCES ${UWB_FILTER_SOURCES} DEPS uwb::model)
