cmake_minimum_required(VERSION 3.18...3.31)

# The version here is the single source of truth: pyproject.toml reads it (regex provider) and the
# C++ header <jndmesh/version.hpp> is generated from it.
project(jndmesh VERSION 0.1.0 LANGUAGES CXX)

include(CMakeDependentOption)
include(GNUInstallDirs)

if(DEFINED SKBUILD)  # set by scikit-build-core (to "2"), i.e. `pip install .`
  set(_jndmesh_python_default ON)
else()
  set(_jndmesh_python_default OFF)
endif()
option(JNDMESH_BUILD_PYTHON "Build the pybind11 extension module jndmesh._core" ${_jndmesh_python_default})
option(JNDMESH_BUILD_TESTS "Build the C++ unit tests (Catch2) and register them with CTest" OFF)
option(JNDMESH_USE_OPENMP "Parallelize with OpenMP (results are identical without it)" ON)
option(JNDMESH_INSTALL "Install headers, library and the CMake package config" ON)
option(JNDMESH_BUILD_FUZZERS "Build the libFuzzer targets (Clang; see fuzz/CMakeLists.txt)" OFF)
if(JNDMESH_BUILD_FUZZERS)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
# Sanitizers for every target of this build, e.g. -DJNDMESH_SANITIZE=address,undefined (GCC/Clang).
set(JNDMESH_SANITIZE "" CACHE STRING "Comma-separated -fsanitize= list for all targets (empty: none)")
if(JNDMESH_SANITIZE)
  add_compile_options(-fsanitize=${JNDMESH_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${JNDMESH_SANITIZE})
  # The environment of every test under sanitizers: OpenMesh leaks its diagnostic-stream targets
  # (cmake/lsan.supp); everything else must be clean.
  set(JNDMESH_SANITIZER_ENV
    "LSAN_OPTIONS=suppressions=${PROJECT_SOURCE_DIR}/cmake/lsan.supp;ASAN_OPTIONS=detect_leaks=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# The library is static by default (and position-independent so the Python module can embed it);
# -DBUILD_SHARED_LIBS=ON builds a shared libjndmesh instead.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)  # imported targets OpenMeshCore, OpenMeshTools
if(JNDMESH_USE_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
endif()

configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/include/jndmesh/version.hpp @ONLY)

add_library(jndmesh
  cpp/src/analyze.cpp
  cpp/src/array_view.cpp
  cpp/src/contrast.cpp
  cpp/src/csf.cpp
  cpp/src/frequency.cpp
  cpp/src/masking.cpp
  cpp/src/memory.cpp
  cpp/src/regularity.cpp
  cpp/src/render.cpp
  cpp/src/roughness.cpp
  cpp/src/scene.cpp
  cpp/src/seen_faces.cpp
  cpp/src/simplification.cpp
  cpp/src/subdivision.cpp
  cpp/src/visibility.cpp
  cpp/src/errors.cpp
  cpp/src/io.cpp
  cpp/src/io_checks.cpp
  cpp/src/ply_checks.cpp
  cpp/src/openmesh_io.cpp
  cpp/src/jnd.cpp
  cpp/src/jnd_fast.cpp
  cpp/src/jnd_fast_anchor.cpp
  cpp/src/jnd_fast_cache.cpp
  cpp/src/jnd_fast_face_scan.cpp
  cpp/src/jnd_fast_faces.cpp
  cpp/src/jnd_fast_pairs.cpp
  cpp/src/jnd_fast_point.cpp
  cpp/src/jnd_reference.cpp
  cpp/src/jnd_kernels.cpp
  cpp/src/light_set.cpp
  cpp/src/mesh.cpp
  cpp/src/normals.cpp
  cpp/src/parallel.cpp
)
add_library(jndmesh::jndmesh ALIAS jndmesh)
# The batched shading loop (extremes_exact_cosines) vectorizes only when sqrt need not set errno and
# comparisons may be evaluated unconditionally (selects instead of branches); jndmesh reads neither errno
# nor floating-point exception flags.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(cpp/src/contrast.cpp PROPERTIES COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
endif()
target_compile_features(jndmesh PUBLIC cxx_std_17)
set_target_properties(jndmesh PROPERTIES CXX_EXTENSIONS OFF VERSION ${PROJECT_VERSION}
                                         SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
target_include_directories(jndmesh PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# OpenMesh's headers need _USE_MATH_DEFINES on some platforms; its types appear in our public headers.
target_compile_definitions(jndmesh PUBLIC _USE_MATH_DEFINES)
target_link_libraries(jndmesh PUBLIC Eigen3::Eigen OpenMeshCore OpenMeshTools)
if(JNDMESH_SANITIZE)
  # A program using the instrumented library must be instrumented too (Eigen, for one, allocates
  # differently under AddressSanitizer, and inline code in the headers frees what the library allocated)
  # and link the runtimes: carried by the target, and by the installed jndmesh::jndmesh.
  target_compile_options(jndmesh INTERFACE -fsanitize=${JNDMESH_SANITIZE} -fno-omit-frame-pointer)
  target_link_options(jndmesh INTERFACE -fsanitize=${JNDMESH_SANITIZE})
endif()
if(JNDMESH_USE_OPENMP)
  target_link_libraries(jndmesh PUBLIC OpenMP::OpenMP_CXX)
  target_compile_definitions(jndmesh PUBLIC JNDMESH_WITH_OPENMP=1)
else()
  target_compile_options(jndmesh PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wno-unknown-pragmas>)
endif()
target_compile_options(jndmesh PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>)
# Neither changes a value: the library never reads errno or the floating-point exception flags. They let
# the compiler vectorize loops that take square roots and select between both sides of a condition
# (the shading of a face under a whole light set, contrast.cpp).
target_compile_options(jndmesh PRIVATE $<$<CXX_COMPILER_ID:GNU,Clang>:-fno-math-errno -fno-trapping-math>)

if(JNDMESH_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 CONFIG REQUIRED)
  pybind11_add_module(_core MODULE cpp/bindings/module.cpp cpp/bindings/mesh_bindings.cpp
                    cpp/bindings/model_bindings.cpp cpp/bindings/jnd_bindings.cpp
                    cpp/bindings/applications_bindings.cpp)
  target_link_libraries(_core PRIVATE jndmesh::jndmesh)
  target_compile_definitions(_core PRIVATE JNDMESH_VERSION_INFO=${PROJECT_VERSION})
  install(TARGETS _core LIBRARY DESTINATION jndmesh COMPONENT python)
endif()

if(JNDMESH_INSTALL AND NOT SKBUILD)
  include(CMakePackageConfigHelpers)
  set(JNDMESH_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/jndmesh)
  install(TARGETS jndmesh EXPORT jndmeshTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY cpp/include/jndmesh DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/include/jndmesh/version.hpp
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/jndmesh)
  install(EXPORT jndmeshTargets NAMESPACE jndmesh:: DESTINATION ${JNDMESH_CMAKE_DIR})
  configure_package_config_file(cmake/jndmeshConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/jndmeshConfig.cmake INSTALL_DESTINATION ${JNDMESH_CMAKE_DIR})
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/jndmeshConfigVersion.cmake
    COMPATIBILITY SameMinorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/jndmeshConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/jndmeshConfigVersion.cmake
          DESTINATION ${JNDMESH_CMAKE_DIR})
endif()

if(JNDMESH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
  add_subdirectory(fuzz)
endif()
