// Compressed sparse rows (CSR): a flat list of index lists, the layout jndmesh uses for every
// neighbourhood (one-ring faces, two-ring faces, vertex neighbours). Row i is
// indices[offsets[i] .. offsets[i+1]); rows are sorted ascending, so the layout is deterministic.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace jndmesh {

struct Adjacency {
  std::vector<std::int32_t> offsets{0};  ///< size rows() + 1, offsets[0] == 0
  std::vector<std::int32_t> indices;     ///< size offsets.back()

  /// A contiguous, read-only range of indices (one row).
  struct Row {
    const std::int32_t* first;
    const std::int32_t* last;
    const std::int32_t* begin() const { return first; }
    const std::int32_t* end() const { return last; }
    std::size_t size() const { return static_cast<std::size_t>(last - first); }
    bool empty() const { return first == last; }
    std::int32_t operator[](std::size_t k) const { return first[k]; }
  };

  std::size_t rows() const { return offsets.size() - 1; }
  std::size_t nnz() const { return indices.size(); }
  Row operator[](std::size_t i) const { return Row{indices.data() + offsets[i], indices.data() + offsets[i + 1]}; }
};

}  // namespace jndmesh
