# A separate project that uses an installed jndmesh the way a C++ mesh tool would.
cmake_minimum_required(VERSION 3.18)
project(jndmesh_consumer LANGUAGES CXX)
find_package(jndmesh 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE jndmesh::jndmesh)
