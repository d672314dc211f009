// The fast search's per-vertex cache under a light set (internal): the initial contrast of every face a
// regularity fit reads, under each light, and each two-ring face's fit as slots (MODEL_NOTES §5, Eq. 11).
// LocalRegularity computes the same regularities; this cache shares their rows between the lights and
// the faces of one vertex.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "jnd_fast.hpp"
#include "jndmesh/contrast.hpp"
#include "jndmesh/regularity.hpp"

namespace jndmesh::detail {

class LightSetCache {
 public:
  LightSetCache(const Context& ctx, const VertexLights& lights, bool bounded)
      : ctx_(ctx), lights_(lights), bounded_(bounded), face_slot_(ctx.mesh.n_faces(), -1) {}

  // A new vertex v, its lights started: the previous vertex's entries dropped, v's two-ring faces
  // given slots 0 .. n - 1 in two_ring_faces' order.
  void start(std::int32_t v);
  // `n` two-ring faces' fits, reset unless `reuse` (the same vertex).
  void start_fits(std::size_t n, bool reuse);
  // A face's normals, prepared for the exact extremes (a face with a slot).
  const PreparedNormals& prepared(std::int32_t face) const {
    return slot_prepared_[static_cast<std::size_t>(face_slot_[static_cast<std::size_t>(face)])];
  }
  // The regularity of two-ring face i (mesh face f) under light j, as LocalRegularity computes it (the
  // same rows in the same order). `units`: the two-ring's units, unit-major, whose c0 are the two-ring
  // faces' contrasts under each light.
  double regularity(int i, std::int32_t f, int j, const std::vector<UnitLight>& units);

 private:
  // A face's row of the regularity fit (Eq. 11) as slots: the face's own, then its edge neighbours' (-1: none).
  using RowSlots = std::array<std::int32_t, 4>;
  RowSlots row_slots(std::int32_t g);
  // The row under light j: the neighbours' contrasts in descending order (a missing one counts as 0,
  // MODEL_NOTES §5), and the face's own contrast.
  double row_under(const RowSlots& r, int j, Eigen::Vector3d& a);
  // The contrast of a slot's face under light j before the move (the light's two-ring column filled).
  double base_contrast(std::int32_t slot, int j) {
    const std::size_t at = static_cast<std::size_t>(j) * slot_cap_ + static_cast<std::size_t>(slot);
    return slot_stamp_[at] == row_stamp_ ? slot_contrast_[at] : shade_slot(slot, j, at);
  }
  double shade_slot(std::int32_t slot, int j, std::size_t at);
  std::int32_t slot_for(std::int32_t g);  // a face's entry

  const Context& ctx_;
  const VertexLights& lights_;
  const bool bounded_;
  std::optional<LocalRegularity> regularity_;  // built on first use: it holds per-face scratch
  std::vector<std::int32_t> face_slot_;        // per mesh face: its slot (-1: none)
  std::vector<std::int32_t> slot_faces_;
  std::vector<PreparedNormals> slot_prepared_;
  // Per light and slot (light-major: a fit under one light reads one run of memory): the contrasts of
  // the faces outside the two-ring (those of the two-ring are its units' c0), valid where the stamp is
  // this vertex's.
  std::vector<double> slot_contrast_;
  std::vector<std::uint32_t> slot_stamp_;
  std::size_t slot_cap_ = 0;               // slots per light in those
  std::size_t ring_slots_ = 0;             // slots 0 .. ring_slots_ - 1: the two-ring
  std::vector<std::uint32_t> ring_stamp_;  // per light: its two-ring units' c0 copied into the slots
  std::uint32_t row_stamp_ = 0;            // one per vertex
  // Per two-ring face, its fit as slots, built on its first fit at this vertex: its own row, and its
  // neighbourhood's rows in LocalRegularity's order.
  struct FitTable {
    bool own_built = false, rows_built = false;
    RowSlots own{};
    std::vector<RowSlots> rows;
  };
  std::vector<FitTable> fit_tables_;
  std::vector<std::int32_t> neighborhood_;  // scratch
};

}  // namespace jndmesh::detail
