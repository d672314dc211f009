#include "fuzz_targets.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

#include <jndmesh/jndmesh.hpp>

namespace jndmesh_fuzz {

void read_mesh_bytes(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return;
  // OM is not fuzzed in-process: OpenMesh's OM reader is not memory-safe on malformed files, so jndmesh
  // runs it in a child process (io.cpp), whose sanitizer reports a fuzzer would count as its own.
  // The replay (ordinary build) still feeds OM inputs through the child: first byte 4.
  static const char* kExt[] = {".ply", ".obj", ".off", ".stl", ".om"};
#ifdef JNDMESH_FUZZING
  if (data[0] % 5 == 4) return;
#endif
  const std::string path =
      (std::filesystem::temp_directory_path() / ("jndmesh_fuzz_" + std::to_string(::getpid()) + kExt[data[0] % 5]))
          .string();
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  try {
    const jndmesh::Mesh m = jndmesh::read_mesh(path);
    (void)m.statistics();
  } catch (const jndmesh::Error&) {
  }
  std::remove(path.c_str());
}

void mesh_from_bytes(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return;
  const int nv = data[0] % 32, nf = data[1] % 48;
  const std::size_t need = 2 + 12 * static_cast<std::size_t>(nv) + 12 * static_cast<std::size_t>(nf);
  if (size < need) return;
  Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor> V(nv, 3);
  Eigen::Matrix<std::int32_t, Eigen::Dynamic, 3, Eigen::RowMajor> F(nf, 3);
  if (nv > 0) std::memcpy(V.data(), data + 2, 12 * static_cast<std::size_t>(nv));  // (empty matrices hold no pointer)
  if (nf > 0) std::memcpy(F.data(), data + 2 + 12 * static_cast<std::size_t>(nv), 12 * static_cast<std::size_t>(nf));
  try {
    const jndmesh::Mesh m(V, F);
    const jndmesh::Scene scene;
    (void)jndmesh::analyze(m, scene);
    jndmesh::JndOptions o;
    (void)jndmesh::jnd(m, scene, nullptr, o);
    (void)jndmesh::roughness(m);
  } catch (const jndmesh::Error&) {
  }
}

void numbers_from_bytes(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> tok(1);
  for (std::size_t i = 0; i < size && tok.size() <= 9; ++i) {
    const char c = static_cast<char>(data[i]);
    if (c == '|')
      tok.emplace_back();
    else if (c > ' ' && c < 127)
      tok.back() += c;  // a token is printable and holds no white space
  }
  if (tok.size() < 9) return;
  tok.resize(9);
  for (const auto& t : tok)
    if (t.empty() || t[0] == '#') return;  // a comment is not a number
  std::string v[3];
  for (int k = 0; k < 3; ++k) v[k] = tok[3 * k] + " " + tok[3 * k + 1] + " " + tok[3 * k + 2];
  const std::string files[4][2] = {
      {".obj", "v " + v[0] + "\nv " + v[1] + "\nv " + v[2] + "\nf 1 2 3\n"},
      {".off", "OFF\n3 1 0\n" + v[0] + "\n" + v[1] + "\n" + v[2] + "\n3 0 1 2\n"},
      {".ply",
       "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
       "element face 1\nproperty list uchar int vertex_indices\nend_header\n" +
           v[0] + "\n" + v[1] + "\n" + v[2] + "\n3 0 1 2\n"},
      {".stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex " + v[0] + "\nvertex " + v[1] + "\nvertex " + v[2] +
                   "\nendloop\nendfacet\nendsolid t\n"}};
  for (const auto& file : files) {
    const std::string path =
        (std::filesystem::temp_directory_path() / ("jndmesh_fuzz_numbers_" + std::to_string(::getpid()) + file[0]))
            .string();
    {
      std::ofstream f(path, std::ios::binary);
      f << file[1];
    }
    try {
      const jndmesh::Mesh m = jndmesh::read_mesh(path);
      const auto V = m.vertices();
      if (V.rows() != 3) std::abort();
      for (int k = 0; k < 9; ++k) {
        char* end = nullptr;
        const double want = static_cast<float>(std::strtod(tok[k].c_str(), &end));
        if (*end != '\0' || V(k / 3, k % 3) != want) {
          std::fprintf(stderr, "%s read '%s' as %.9g\n", file[0].c_str(), tok[k].c_str(), V(k / 3, k % 3));
          std::abort();
        }
      }
    } catch (const jndmesh::Error&) {
    }
    std::remove(path.c_str());
  }
}

}  // namespace jndmesh_fuzz
