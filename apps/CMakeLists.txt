add_subdirectory(uwbkit)
