// Reading and writing meshes with OpenMesh's readers and writers: OBJ, OFF, PLY (ASCII and binary),
// STL (ASCII and binary) and OM. A file is first read as a polygon soup, exactly as stored (vertex
// order, face order, orientation), then built through the same validation as Mesh(vertices, faces),
// so a file and an array with the same content give the same mesh and the same errors.
//
// Precision: OpenMesh 9 reads OBJ, OFF, PLY and STL coordinates in single precision and writes OFF,
// PLY and STL in single precision; OM keeps doubles both ways. OBJ is written by jndmesh with 17
// significant digits (OpenMesh's OBJ writer prints 17 fixed decimals, which loses small values).
//
// Text files are checked before OpenMesh parses them, because its parsers skip what they cannot read:
// every vertex coordinate must be a finite number within single precision, and an OBJ face must not
// repeat a vertex.
//
// Errors: IOError for a file that cannot be opened, is empty, has an unsupported extension, cannot be
// parsed or holds fewer elements than its header declares (truncated); InvalidInput / IndexOutOfRange
// for content that is not a valid mesh (the message starts with the path).
//
// OpenMesh's readers and writers keep state in process-wide singletons, so jndmesh serializes its
// calls into them with a mutex: reading or writing from several threads is safe, but not parallel.
#pragma once

#include <string>
#include <vector>

#include "jndmesh/mesh.hpp"

namespace jndmesh {

struct ReadOptions {
  /// Faces with more than three vertices are split into a triangle fan around their first vertex
  /// (in file order, so a quad (a, b, c, d) becomes (a, b, c), (a, c, d)). When false, such a face
  /// raises InvalidInput instead.
  bool triangulate = true;
};

enum class Encoding {
  Auto,    ///< binary for PLY, STL and OM; ASCII for OBJ and OFF
  Binary,  ///< binary (PLY, STL, OM, OFF)
  Ascii    ///< text, coordinates written with 17 significant digits (round-trips doubles exactly)
};

struct WriteOptions {
  Encoding encoding = Encoding::Auto;
};

/// Reads a mesh; the format follows the file extension (case-insensitive).
Mesh read_mesh(const std::string& path, const ReadOptions& options = {});

/// Writes a mesh atomically: to a temporary file in the same folder, renamed over `path` only once
/// it is complete, so an error never leaves a partial file (or destroys an existing one).
void write_mesh(const Mesh& mesh, const std::string& path, const WriteOptions& options = {});

/// File extensions jndmesh reads and writes (lower case, with the dot).
std::vector<std::string> supported_extensions();

}  // namespace jndmesh
