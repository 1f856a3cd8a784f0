# A tiny project that uses an installed uwbkit through find_package, as a user's would.
cmake_minimum_required(VERSION 3.25)
project(uwbkit_consumer LANGUAGES CXX)
find_package(uwbkit REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE uwb::solve uwb::io)
