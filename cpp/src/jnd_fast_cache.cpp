// The fast search's light-set cache: see jnd_fast_cache.hpp.
#include "jnd_fast_cache.hpp"

#include <algorithm>
#include <functional>

namespace jndmesh::detail {

void LightSetCache::start(std::int32_t v) {
  for (const std::int32_t g : slot_faces_) face_slot_[static_cast<std::size_t>(g)] = -1;
  slot_faces_.clear();
  ++row_stamp_;
  const std::size_t nL = lights_.size();
  ring_stamp_.resize(nL, 0);
  if (slot_contrast_.size() < slot_cap_ * nL) {  // more lights than before
    slot_contrast_.resize(slot_cap_ * nL);
    slot_stamp_.resize(slot_cap_ * nL, 0);
  }
  for (const std::int32_t g : ctx_.mesh.two_ring_faces()[static_cast<std::size_t>(v)]) slot_for(g);
  ring_slots_ = slot_faces_.size();
}

void LightSetCache::start_fits(std::size_t n, bool reuse) {
  if (fit_tables_.size() < n) fit_tables_.resize(n);
  if (!reuse)
    for (FitTable& t : fit_tables_) t.own_built = t.rows_built = false;
}

std::int32_t LightSetCache::slot_for(std::int32_t g) {
  const Mesh& mesh = ctx_.mesh;
  std::int32_t& slot = face_slot_[static_cast<std::size_t>(g)];
  if (slot < 0) {
    slot = static_cast<std::int32_t>(slot_faces_.size());
    slot_faces_.push_back(g);
    Eigen::Matrix3d N;
    for (int k = 0; k < 3; ++k) N.col(k) = mesh.vertex_normals().row(mesh.faces()(g, k)).transpose();
    if (slot_prepared_.size() < slot_faces_.size()) slot_prepared_.resize(slot_faces_.size());
    slot_prepared_[static_cast<std::size_t>(slot)] = prepare_normals(N);
    if (slot_faces_.size() > slot_cap_) {  // grow, keeping this vertex's entries
      const std::size_t cap = std::max<std::size_t>(256, 2 * slot_cap_), nL = lights_.size();
      std::vector<double> contrast(cap * nL);
      std::vector<std::uint32_t> stamp(cap * nL, 0);
      for (std::size_t j = 0; j < nL && slot_cap_ > 0; ++j) {
        std::copy_n(slot_contrast_.begin() + static_cast<std::ptrdiff_t>(j * slot_cap_), slot_cap_,
                    contrast.begin() + static_cast<std::ptrdiff_t>(j * cap));
        std::copy_n(slot_stamp_.begin() + static_cast<std::ptrdiff_t>(j * slot_cap_), slot_cap_,
                    stamp.begin() + static_cast<std::ptrdiff_t>(j * cap));
      }
      slot_contrast_.swap(contrast);
      slot_stamp_.swap(stamp);
      slot_cap_ = cap;
    }
  }
  return slot;
}

double LightSetCache::shade_slot(std::int32_t slot, int j, std::size_t at) {
  const PreparedNormals& pn = slot_prepared_[static_cast<std::size_t>(slot)];
  const Eigen::Vector3d& l = lights_.dirs[static_cast<std::size_t>(j)];
  double c;
  if (bounded_ && pn.hemisphere) {
    FaceExtremes e;  // only the two cosines matter for a contrast
    extremes_exact_cosines(pn, l, &e.y_max, &e.y_min);
    c = contrast_of(ctx_, e);
  } else if (bounded_) {
    c = contrast_of(ctx_, extremes_exact(pn, l));
  } else {
    const Mesh& mesh = ctx_.mesh;
    const std::int32_t g = slot_faces_[static_cast<std::size_t>(slot)];
    Eigen::Matrix3d P;
    for (int k = 0; k < 3; ++k) P.col(k) = mesh.vertices().row(mesh.faces()(g, k)).transpose();
    c = contrast_of(ctx_, extremes(lights_.lights[static_cast<std::size_t>(j)], ctx_.scene.method, pn.N, P));
  }
  slot_contrast_[at] = c;
  slot_stamp_[at] = row_stamp_;
  return c;
}

LightSetCache::RowSlots LightSetCache::row_slots(std::int32_t g) {
  RowSlots r;
  r[0] = slot_for(g);
  for (int k = 0; k < 3; ++k) {
    const std::int32_t h = ctx_.mesh.face_adjacency()(g, k);
    r[static_cast<std::size_t>(k) + 1] = h >= 0 ? slot_for(h) : -1;
  }
  return r;
}

double LightSetCache::row_under(const RowSlots& r, int j, Eigen::Vector3d& a) {
  for (int k = 0; k < 3; ++k) {
    const std::int32_t h = r[static_cast<std::size_t>(k) + 1];
    a[k] = h >= 0 ? base_contrast(h, j) : 0.0;
  }
  std::sort(a.data(), a.data() + 3, std::greater<double>());
  return base_contrast(r[0], j);
}

double LightSetCache::regularity(int i, std::int32_t f, int j, const std::vector<UnitLight>& units) {
  if (!regularity_) regularity_.emplace(ctx_.mesh, ctx_.scene);
  const std::size_t nL = lights_.size(), jj = static_cast<std::size_t>(j);
  if (ring_stamp_[jj] != row_stamp_) {  // the two-ring's contrasts, set up with the units
    for (std::size_t k = 0; k < ring_slots_; ++k) {
      const std::size_t at = jj * slot_cap_ + k;
      slot_contrast_[at] = units[k * nL + jj].c0;
      slot_stamp_[at] = row_stamp_;
    }
    ring_stamp_[jj] = row_stamp_;
  }
  FitTable& table = fit_tables_[static_cast<std::size_t>(i)];
  if (!table.own_built) table.own = row_slots(f), table.own_built = true;
  Eigen::Vector3d own_a;
  const double own_c = row_under(table.own, j, own_a);
  if (own_a.isZero(0.0)) return std::fabs(own_c);  // the prediction is 0 whatever the fit
  if (!table.rows_built) {
    regularity_->neighborhood(f, neighborhood_);
    table.rows.clear();
    for (const std::int32_t g : neighborhood_) table.rows.push_back(row_slots(g));
    table.rows_built = true;
  }
  RegularityFit fit;
  Eigen::Vector3d a;
  for (const RowSlots& r : table.rows) {
    const double c = row_under(r, j, a);
    fit.add(a, c);
  }
  return fit.residual(own_c, own_a);
}

}  // namespace jndmesh::detail
