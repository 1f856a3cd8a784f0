# One library per module; each uses only the ones listed before it (DESIGN.md "floors").
add_subdirectory(core)
add_subdirectory(model)
add_subdirectory(solve)
add_subdirectory(filter)
add_subdirectory(sync)
add_subdirectory(follow)
add_subdirectory(sim)
add_subdirectory(io)
