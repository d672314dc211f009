# Builds jndmesh from source (with the JNDMESH_USE_OPENMP given) and the dump tool against it.
cmake_minimum_required(VERSION 3.18)
project(jndmesh_dump LANGUAGES CXX)
add_subdirectory(${JNDMESH_SOURCE_DIR} jndmesh)
add_executable(jndmesh_dump dump.cpp)
target_link_libraries(jndmesh_dump PRIVATE jndmesh::jndmesh)
