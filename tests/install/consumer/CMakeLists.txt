# A project of someone else's: it knows only the installed tree (find_package(sabodem CONFIG)).
cmake_minimum_required(VERSION 3.25)
project(sabodem_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(sabodem CONFIG REQUIRED)
add_executable(bounce bounce.cc)
target_link_libraries(bounce PRIVATE sabodem::engine)
# this project has an engine/ folder of its own, with an engine/core/math.h, on its include path:
# the installed headers must never pick it up in place of theirs
target_include_directories(bounce PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
