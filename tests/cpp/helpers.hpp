// Shared helpers for the C++ tests: small analytic meshes and the location of the real meshes.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <catch2/catch.hpp>
#include <jndmesh/jndmesh.hpp>

namespace testing {

using V3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using F3 = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

/// Regular tetrahedron-like simplex with outward faces.
inline jndmesh::Mesh tetrahedron() {
  V3 V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  F3 F(4, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return jndmesh::Mesh(V, F);
}

/// An n x n grid of unit squares in the plane z = 0, two triangles per square, counter-clockwise.
inline jndmesh::Mesh plane_grid(int n) {
  V3 V((n + 1) * (n + 1), 3);
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) V.row(j * (n + 1) + i) << i, j, 0.0;
  F3 F(2 * n * n, 3);
  int t = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      F.row(t++) << a, b, d;
      F.row(t++) << a, d, c;
    }
  return jndmesh::Mesh(V, F);
}

/// Folder of the shared real meshes: $JNDMESH_MESHES, else ../shared/meshes beside the sources.
inline std::filesystem::path meshes_dir() {
  if (const char* env = std::getenv("JNDMESH_MESHES")) return env;
  return JNDMESH_DEFAULT_MESHES;
}

/// Path of a shared real mesh, or "" when the folder is absent. Absent meshes skip the test (CTest
/// reads "jndmesh-skip" as a skip), except under CI, where they fail it: CI always has them.
inline std::string real_mesh(const std::string& name) {
  const auto p = meshes_dir() / name;
  if (std::filesystem::exists(p)) return p.string();
  if (std::getenv("CI")) FAIL("real mesh " << p << " is missing under CI");
  WARN("jndmesh-skip: real mesh " << p << " is absent");
  return "";
}

inline std::string sample_mesh() { return JNDMESH_SAMPLE_MESH; }

}  // namespace testing
