find_package(Catch2 2.13 REQUIRED)
include(Catch)

add_executable(jndmesh_tests
  main.cpp
  test_mesh.cpp
  test_io.cpp
  test_model.cpp
  test_jnd.cpp
  test_roughness.cpp
  test_subdivision.cpp
  test_render.cpp
  test_bad_input.cpp
  test_memory.cpp
  test_visibility.cpp
  test_io_checks.cpp
  test_jnd_bounds.cpp
  test_jnd_point_bounds.cpp
)
target_link_libraries(jndmesh_tests PRIVATE jndmesh::jndmesh Catch2::Catch2)
# The internal headers of units tested directly (io_checks.hpp: the pre-parse checks on byte strings).
target_include_directories(jndmesh_tests PRIVATE ${PROJECT_SOURCE_DIR}/cpp/src)
# Real meshes: JNDMESH_MESHES at test time, else ../shared/meshes beside the source tree.
get_filename_component(JNDMESH_DEFAULT_MESHES "${PROJECT_SOURCE_DIR}/../shared/meshes" ABSOLUTE)
target_compile_definitions(jndmesh_tests PRIVATE
  JNDMESH_DEFAULT_MESHES="${JNDMESH_DEFAULT_MESHES}"
  JNDMESH_SAMPLE_MESH="${PROJECT_SOURCE_DIR}/python/jndmesh/data/spot_2930.ply")
if(JNDMESH_SANITIZE)
  # OpenMesh leaks its diagnostic-stream targets (cmake/lsan.supp); everything else must be clean.
  catch_discover_tests(jndmesh_tests PROPERTIES ENVIRONMENT "${JNDMESH_SANITIZER_ENV}")
else()
  catch_discover_tests(jndmesh_tests)
endif()

# The installed package works for a separate project: cmake --install, then find_package(jndmesh).
add_test(NAME install_and_find_package
  COMMAND ${CMAKE_COMMAND}
    -DBUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
    -DSAMPLE=${PROJECT_SOURCE_DIR}/python/jndmesh/data/spot_2930.ply
    -DGENERATOR=${CMAKE_GENERATOR}
    -DVERSION=${PROJECT_VERSION}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/run_consumer.cmake)

# JNDMESH_USE_OPENMP=OFF gives the same bytes as the OpenMP build on 2 threads.
add_executable(jndmesh_dump dump/dump.cpp)
target_link_libraries(jndmesh_dump PRIVATE jndmesh::jndmesh)
if(JNDMESH_USE_OPENMP)
  if(DEFINED ENV{JNDMESH_MESHES})
    set(_dump_mesh "$ENV{JNDMESH_MESHES}/bimba_8857.ply")
  else()
    set(_dump_mesh "${JNDMESH_DEFAULT_MESHES}/bimba_8857.ply")
  endif()
  if(NOT EXISTS "${_dump_mesh}")
    set(_dump_mesh "${PROJECT_SOURCE_DIR}/python/jndmesh/data/spot_2930.ply")
  endif()
  add_test(NAME serial_build_gives_identical_results
    COMMAND ${CMAKE_COMMAND}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DDUMP_DIR=${CMAKE_CURRENT_SOURCE_DIR}/dump
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/serial_work
      -DGENERATOR=${CMAKE_GENERATOR}
      -DPARALLEL_DUMP=$<TARGET_FILE:jndmesh_dump>
      -DMESH=${_dump_mesh}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_serial_compare.cmake)
endif()

if(JNDMESH_SANITIZE)
  foreach(t install_and_find_package serial_build_gives_identical_results)
    if(TEST ${t})
      set_tests_properties(${t} PROPERTIES ENVIRONMENT "${JNDMESH_SANITIZER_ENV}")
    endif()
  endforeach()
endif()
