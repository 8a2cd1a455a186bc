# A program of someone else's that uses texbake as a library: it knows only
# the installed package (find_package), not texbake's source tree.
cmake_minimum_required(VERSION 3.20)
project(texbake_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(texbake 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE texbake::texbake)
