# CTest driver: install the freshly built jndmesh into a scratch prefix, build the consumer project
# against it with find_package(jndmesh), run it and check what it prints.
# Inputs: BUILD_DIR, CONSUMER_DIR, WORK_DIR, SAMPLE, GENERATOR, VERSION.
file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")

include(${CMAKE_CURRENT_LIST_DIR}/run_helpers.cmake)

run(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
foreach(f include/jndmesh/jndmesh.hpp include/jndmesh/version.hpp)
  if(NOT EXISTS "${prefix}/${f}")
    message(FATAL_ERROR "not installed: ${f}")
  endif()
endforeach()
file(GLOB_RECURSE configs "${prefix}/*/jndmeshConfig.cmake" "${prefix}/*/jndmeshConfigVersion.cmake")
list(LENGTH configs n_configs)
if(NOT n_configs EQUAL 2)
  message(FATAL_ERROR "package config files not installed: ${configs}")
endif()

run(${CMAKE_COMMAND} -S "${CONSUMER_DIR}" -B "${WORK_DIR}/build" -G "${GENERATOR}"
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run("${WORK_DIR}/build/consumer" "${SAMPLE}")
message(STATUS "consumer printed:\n${last_output}")
if(NOT last_output MATCHES "jndmesh ${VERSION}: 2930 vertices, 5856 faces, euler 2")
  message(FATAL_ERROR "unexpected consumer output:\n${last_output}")
endif()
if(NOT last_output MATCHES "visibility S = [0-9.e+-]+ \\((in)?visible\\)")
  message(FATAL_ERROR "the consumer could not ask the visibility score:\n${last_output}")
endif()
if(NOT last_output MATCHES "caught jndmesh::IOError: '/nonexistent/mesh.ply': no such file")
  message(FATAL_ERROR "the consumer did not catch the typed exception:\n${last_output}")
endif()
