// The functions the fuzzers drive (fuzz/*.cpp, libFuzzer) and the regression test replays
// (fuzz/replay.cpp, ordinary builds): each takes arbitrary bytes and must either succeed or throw a
// jndmesh::Error; anything else (a crash, a sanitizer report, another exception) is a bug.
#pragma once

#include <cstddef>
#include <cstdint>

namespace jndmesh_fuzz {

/// The bytes after the first are a mesh file; the first byte picks the format (ply, obj, off, stl, om;
/// om only outside the fuzzer build, see fuzz_targets.cpp).
void read_mesh_bytes(const std::uint8_t* data, std::size_t size);

/// The bytes are a tiny mesh: vertex and face counts, float32 coordinates, int32 indices; a valid one is
/// analyzed and its JND profile computed.
void mesh_from_bytes(const std::uint8_t* data, std::size_t size);

/// Differential: the bytes are nine number spellings (split at '|'), written as the coordinates of one
/// triangle in OBJ, OFF, ASCII PLY and ASCII STL. A file either raises a jndmesh::Error or loads exactly
/// the numbers it spells (strtod of the whole token, rounded to float); a mismatch aborts, so the fuzzer
/// reports it as a crash. This is the class "the checker accepts a spelling the parser reads otherwise".
void numbers_from_bytes(const std::uint8_t* data, std::size_t size);

}  // namespace jndmesh_fuzz
