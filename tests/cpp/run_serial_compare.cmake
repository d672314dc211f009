# CTest driver: build the library without OpenMP, dump a real mesh with it and with the OpenMP build
# (2 threads), and require identical bytes. Inputs: SOURCE_DIR, DUMP_DIR, WORK_DIR, GENERATOR,
# PARALLEL_DUMP (the OpenMP build's dump tool), MESH.
include(${CMAKE_CURRENT_LIST_DIR}/run_helpers.cmake)

run(${CMAKE_COMMAND} -S "${DUMP_DIR}" -B "${WORK_DIR}" -G "${GENERATOR}" -DCMAKE_BUILD_TYPE=Release
    -DJNDMESH_SOURCE_DIR=${SOURCE_DIR} -DJNDMESH_USE_OPENMP=OFF -DJNDMESH_INSTALL=OFF)
run(${CMAKE_COMMAND} --build "${WORK_DIR}" --target jndmesh_dump)
run("${WORK_DIR}/jndmesh_dump" "${MESH}" "${WORK_DIR}/serial.bin")
if(NOT last_output MATCHES "openmp 0")
  message(FATAL_ERROR "the serial build uses OpenMP: ${last_output}")
endif()
set(ENV{OMP_NUM_THREADS} 2)
run("${PARALLEL_DUMP}" "${MESH}" "${WORK_DIR}/parallel.bin")
if(NOT last_output MATCHES "openmp 1, threads 2")
  message(FATAL_ERROR "the parallel build does not run 2 threads: ${last_output}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${WORK_DIR}/serial.bin" "${WORK_DIR}/parallel.bin"
                RESULT_VARIABLE differ)
if(differ)
  message(FATAL_ERROR "results differ between the OpenMP (2 threads) and the serial build")
endif()
file(SIZE "${WORK_DIR}/serial.bin" bytes)
message(STATUS "identical: ${bytes} bytes")
