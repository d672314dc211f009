// The fast search's face units (smooth and cell shading): see jnd_fast_faces.hpp.
#include "jnd_fast_faces.hpp"

#include <algorithm>
#include <cmath>

#include "jnd_kernels.hpp"
#include "jndmesh/frequency.hpp"

namespace jndmesh::detail {

void MovingNormals::start(const Mesh& mesh, std::int32_t v) {
  if (vertex_slot.empty()) vertex_slot.assign(mesh.n_vertices(), -1);
  for (const std::int32_t w : W) vertex_slot[static_cast<std::size_t>(w)] = -1;  // the previous vertex's
  W.clear();
  W.push_back(v);
  for (const std::int32_t w : mesh.vertex_neighbors()[static_cast<std::size_t>(v)]) W.push_back(w);
  for (std::size_t i = 0; i < W.size(); ++i) vertex_slot[static_cast<std::size_t>(W[i])] = static_cast<std::int32_t>(i);
  s.resize(W.size());
  a.resize(W.size());
  n_t.resize(W.size());
}

void MovingNormals::rates(const Mesh& mesh, std::int32_t v, const Eigen::Vector3d& u) {
  const auto V = mesh.vertices();
  const auto& F = mesh.faces();
  // Area-vector sums of v and its one-ring, and their derivative in t: in a face with v at corner k
  // the area vector (p1 - p0) x (p2 - p0) = p0 x p1 + p1 x p2 + p2 x p0 changes by u x (p_k+1 - p_k+2).
  for (std::size_t i = 0; i < W.size(); ++i) {
    Eigen::Vector3d si = Eigen::Vector3d::Zero(), ai = Eigen::Vector3d::Zero();
    for (const std::int32_t g : mesh.vertex_faces()[static_cast<std::size_t>(W[i])]) {
      const Eigen::Vector3d p0 = V.row(F(g, 0)).transpose(), p1 = V.row(F(g, 1)).transpose(),
                            p2 = V.row(F(g, 2)).transpose();
      si += (p1 - p0).cross(p2 - p0);
      for (int k = 0; k < 3; ++k)
        if (F(g, k) == v) {
          const Eigen::Vector3d pk1 = V.row(F(g, (k + 1) % 3)).transpose(), pk2 = V.row(F(g, (k + 2) % 3)).transpose();
          ai += u.cross(pk1 - pk2);
        }
    }
    s[i] = si;
    a[i] = ai;
  }
}

void MovingNormals::at(double t) {
  for (std::size_t i = 0; i < W.size(); ++i) {
    const Eigen::Vector3d c = s[i] + t * a[i];
    const double n = c.norm();
    n_t[i] = n > 0 ? Eigen::Vector3d(c / n) : Eigen::Vector3d::Zero();
  }
}

FaceUnits::FaceUnits(const FastShared& shared, const Step& step, const VertexLights& lights)
    : Units(shared.ctx, step, lights),
      sh_(shared),
      mesh_(shared.ctx.mesh),
      scan_all_(!shared.fixed_light && shared.bounded),
      point_(shared.fixed_light && std::holds_alternative<PointLight>(shared.ctx.scene.light)) {
  if (!shared.fixed_light) cache_.emplace(shared.ctx, lights, shared.bounded);
}

void FaceUnits::start() {
  normals_.start(mesh_, step_.v);
  if (cache_) cache_->start(step_.v);
}

// `reuse`: the same vertex as the last setup, along another direction: what does not depend on the
// direction (the faces' initial state under every light, their regularities, frequencies and the
// cached contrasts) is kept, the rest (the rates of the normals, the silence bounds, the anchors) redone.
void FaceUnits::setup(bool reuse) {
  const std::int32_t v = step_.v;
  const auto V = mesh_.vertices();
  const auto VN = mesh_.vertex_normals();
  const auto& F = mesh_.faces();
  const std::size_t nL = lights_.size();
  normals_.rates(mesh_, v, step_.u);
  const auto& ring2 = mesh_.two_ring_faces()[static_cast<std::size_t>(v)];
  faces_.resize(ring2.size());
  if (cache_) cache_->start_fits(faces_.size(), reuse);
  for (std::size_t i = 0; i < ring2.size(); ++i) {
    Face& fc = faces_[i];
    fc.id = ring2[i];
    fc.step = fc.prepared_step = 0;  // steps count from 1 at every vertex
    fc.Q = 0.0;
    fc.corner_v = -1;
    double min_dot = 1.0;
    for (int k = 0; k < 3; ++k) {
      const std::int32_t w = F(fc.id, k);
      const std::int32_t slot = normals_.vertex_slot[static_cast<std::size_t>(w)];
      fc.local[k] = static_cast<std::int8_t>(slot);
      fc.N0.col(k) = VN.row(w).transpose();
      fc.P0.col(k) = V.row(w).transpose();
      if (w == v) fc.corner_v = static_cast<std::int8_t>(k);
      fc.q[k] = 0.0;
      if (slot >= 0) {
        const double sn = normals_.s[static_cast<std::size_t>(slot)].norm();
        fc.q[k] = sn > 0 ? normals_.a[static_cast<std::size_t>(slot)].norm() / sn : kInf;
        fc.Q = std::max(fc.Q, fc.q[k]);
      }
    }
    for (int k = 0; k < 3; ++k) min_dot = std::min(min_dot, fc.N0.col(k).dot(fc.N0.col((k + 1) % 3)));
    fc.rho = min_dot > 0 ? std::sqrt(min_dot) : 0.0;
  }

  // Initial state of every face under every light, and the displacement below which it is silent.
  if (!reuse) {
    units_.assign(faces_.size() * nL, UnitLight{});
    anchors_.resize(faces_.size() * nL);
  }
  light_bound_.assign(nL, kInf);
  columns_.y_max.resize(nL), columns_.y_min.resize(nL);
  const Scene& sc = ctx_.scene;
  for (std::size_t i = 0; i < faces_.size(); ++i) {
    const Face& fc = faces_[i];
    // Light sets: the face's initial cosines under every light at once (hemisphere faces).
    const PreparedNormals* base = cache_ ? &cache_->prepared(fc.id) : nullptr;
    const bool batch = !reuse && scan_all_ && base && base->hemisphere;
    if (batch)
      extremes_exact_cosines(*base, lights_.x.data(), lights_.y.data(), lights_.z.data(), nL, columns_.y_max.data(),
                             columns_.y_min.data());
    if (batch && sc.shading == Shading::Smooth && fc.rho > 0.0 && std::isfinite(fc.Q)) {
      setup_lights(static_cast<int>(i));
      continue;
    }
    for (std::size_t j = 0; j < nL; ++j) {
      UnitLight& x = unit(static_cast<int>(i), static_cast<int>(j));
      double y_max = 0.0, y_min = 0.0;  // unquantized extremes
      bool degenerate = false;          // found by sampling: no bound
      if (reuse) {
        x.anchored = false;  // the anchors and t_lb below depend on the direction, nothing else does
        y_max = x.y_max0, y_min = x.y_min0, degenerate = x.degenerate;
      } else if (!cache_) {  // the fixed light: its analysis
        const FaceAnalysis& a = *sh_.analysis;
        degenerate = a.degenerate[fc.id] != 0;
        x.c0 = a.contrast[fc.id];
        x.T0 = x.c0 > 0.0 ? a.threshold[fc.id] : kInf;
        anchor(static_cast<int>(i), static_cast<int>(j)).r0 = a.regularity[fc.id];
        x.has_r0 = true;
        x.dark = a.luminance_max[fc.id] == a.black_luminance;
        if (sc.shading == Shading::Cell) {
          const FaceExtremes e = extremes(lights_.lights[j], sc.method, fc.N0, fc.P0);
          y_max = e.y_max, y_min = e.y_min;
        } else {
          y_max = (a.luminance_max[fc.id] - a.black_luminance) / ctx_.global_luminance;
          y_min = (a.luminance_min[fc.id] - a.black_luminance) / ctx_.global_luminance;
        }
      } else if (batch) {
        y_max = columns_.y_max[j], y_min = columns_.y_min[j];
        FaceExtremes e;
        e.y_max = y_max, e.y_min = y_min;
        x.c0 = contrast_of(ctx_, e);
        x.dark = y_max == 0.0;
      } else {
        const FaceExtremes e =
            sh_.bounded ? extremes_exact(*base, lights_.dirs[j]) : extremes(lights_.lights[j], sc.method, fc.N0, fc.P0);
        y_max = e.y_max, y_min = e.y_min;
        degenerate = e.degenerate;
        x.c0 = contrast_of(ctx_, e);
        x.dark = e.y_max == 0.0;
      }
      if (!reuse) {
        x.A = y_max + y_min + 2.0 * ctx_.black;
        // The fixed light's analysis knows the regularity: the bound over frequencies at its masking slope
        // (computed once per call); light sets: over every regularity (tightened once the face is fitted).
        x.T_lb = !cache_ ? sh_.fixed_T_lb[static_cast<std::size_t>(fc.id)] : sh_.bound(x.c0);
        x.y_max0 = y_max, x.y_min0 = y_min, x.degenerate = degenerate;
      }
      if (!sh_.bounded || fc.rho <= 0.0 || !std::isfinite(fc.Q)) {
        x.t_lb = 0.0;
      } else {
        // Both extremes move by at most the chord of the rotation: 2 sin(phi / 2) >= delta.
        const double delta = sc.shading == Shading::Cell ? std::min(band_edge_distance(y_max, sc.cell_bands),
                                                                    band_edge_distance(y_min, sc.cell_bands))
                                                         : smooth_critical_change(x.A, sh_.kappa * x.T_lb);
        x.t_lb = delta >= 2.0 ? kInf : smallest_displacement(fc.Q, fc.rho, true, sin_of_chord(delta));
        // A dark face stays dark until its brightest normal turns past the terminator (where it is dark
        // its brightest cosine is at most its largest vertex cosine).
        if (!(y_max > 0.0)) {
          const Eigen::Vector3d vc = fc.N0.transpose() * lights_.dirs[j];
          const double cos_a = std::clamp(vc.maxCoeff(), -1.0, 1.0);
          if (cos_a < 0.0) x.t_lb = std::max(x.t_lb, smallest_displacement(fc.Q, fc.rho, true, -cos_a));
        }
      }
      light_bound_[j] = std::min(light_bound_[j], x.t_lb);
    }
  }
  if (scan_all_) {  // the scan's arrays
    const std::size_t n = faces_.size() * nL;
    scan_.c0.resize(n), scan_.kT.resize(n), scan_.t_lb.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const UnitLight& x = units_[k];
      scan_.c0[k] = x.c0, scan_.kT[k] = sh_.kappa * x.T_lb;
      scan_.t_lb[k] = ignored(static_cast<int>(k / nL), x.dark) ? kInf : x.t_lb;
    }
  }
}

void FaceUnits::setup_lights(int i) {
  const std::size_t nL = lights_.size();
  const Face& fc = faces_[static_cast<std::size_t>(i)];
  Columns& cl = columns_;
  cl.A.resize(nL), cl.T_lb.resize(nL), cl.c0.resize(nL), cl.vc.resize(nL), cl.t_lb.resize(nL);
  double *A = cl.A.data(), *T_lb = cl.T_lb.data(), *c0 = cl.c0.data(), *vc = cl.vc.data();
  const double black = ctx_.black;
  const double* y_max = cl.y_max.data();
  const double* y_min = cl.y_min.data();
  const double *lx = lights_.x.data(), *ly = lights_.y.data(), *lz = lights_.z.data();
  for (std::size_t j = 0; j < nL; ++j) {  // contrast_of (smooth: michelson), A
    c0[j] = michelson(y_max[j], y_min[j], black);
    A[j] = y_max[j] + y_min[j] + 2.0 * black;
  }
  for (std::size_t j = 0; j < nL; ++j) T_lb[j] = sh_.bound(c0[j]);
  const double n00 = fc.N0(0, 0), n10 = fc.N0(1, 0), n20 = fc.N0(2, 0), n01 = fc.N0(0, 1), n11 = fc.N0(1, 1),
               n21 = fc.N0(2, 1), n02 = fc.N0(0, 2), n12 = fc.N0(1, 2), n22 = fc.N0(2, 2);
  for (std::size_t j = 0; j < nL; ++j) {  // the largest vertex cosine (a dark face's brightest is below it)
    const double a = n00 * lx[j] + n10 * ly[j] + n20 * lz[j], b = n01 * lx[j] + n11 * ly[j] + n21 * lz[j];
    const double c = n02 * lx[j] + n12 * ly[j] + n22 * lz[j], ab = a < b ? b : a;
    vc[j] = ab < c ? c : ab;
  }
  smooth_silence_bounds(nL, A, y_max, vc, T_lb, sh_.kappa, fc.Q, fc.rho, cl.t_lb.data());
  for (std::size_t j = 0; j < nL; ++j) {
    UnitLight& x = unit(i, static_cast<int>(j));
    x.c0 = c0[j], x.A = A[j], x.T_lb = T_lb[j], x.t_lb = cl.t_lb[j];
    x.dark = y_max[j] == 0.0;
    x.y_max0 = y_max[j], x.y_min0 = y_min[j];
    light_bound_[j] = std::min(light_bound_[j], x.t_lb);
  }
}

Face& FaceUnits::update_face(Face& fc) {
  fc.step = step_.index;
  fc.N = fc.N0;
  fc.P = fc.P0;
  for (int k = 0; k < 3; ++k)
    if (fc.local[k] >= 0) fc.N.col(k) = normals_.n_t[static_cast<std::size_t>(fc.local[k])];
  if (fc.corner_v >= 0) fc.P.col(fc.corner_v) = step_.moved;
  return fc;
}

const Face& FaceUnits::prepared_at_step(int i) {
  Face& fc = face_at_step(i);
  if (fc.prepared_step != step_.index) fc.prepared = prepare_normals(fc.N), fc.prepared_step = step_.index;
  return fc;
}

double FaceUnits::regularity_under(int i, int j) {
  UnitLight& x = unit(i, j);
  FaceAnchor& xa = anchor(i, j);
  if (!x.has_r0) {
    xa.r0 = cache_->regularity(i, faces_[static_cast<std::size_t>(i)].id, j, units_);
    x.has_r0 = true;
  }
  return xa.r0;
}

double FaceUnits::initial_threshold(int i, int j) {
  UnitLight& x = unit(i, j);
  if (std::isnan(x.T0)) {
    if (!(x.c0 > 0.0)) {
      x.T0 = kInf;
    } else {
      const double r0 = regularity_under(i, j);
      x.T0 = face_threshold(ctx_, x.c0, r0, initial_frequency(i, j));
      // r0 known: the unit's bound over frequencies tightens to its masking slope (later steps skip more).
      x.T_lb = std::max(x.T_lb, std::min(x.T0, sh_.threshold_lower_bound_at(x.c0, r0)));
      if (scan_all_)
        scan_.kT[static_cast<std::size_t>(i) * lights_.size() + static_cast<std::size_t>(j)] = sh_.kappa * x.T_lb;
    }
  }
  return x.T0;
}

double FaceUnits::initial_frequency(int i, int j) {
  UnitLight& x = unit(i, j);
  FaceAnchor& xa = anchor(i, j);
  if (!x.has_f0) {
    const Face& fc = faces_[static_cast<std::size_t>(i)];
    const FaceExtremes e = sh_.bounded
                               ? extremes_exact(cache_->prepared(fc.id), lights_.dirs[static_cast<std::size_t>(j)])
                               : extremes(lights_.lights[static_cast<std::size_t>(j)], ctx_.scene.method, fc.N0, fc.P0);
    xa.f0 = spatial_frequency(fc.P0 * e.b_min, fc.P0 * e.b_max, ctx_.view);
    x.has_f0 = true;
  }
  return xa.f0;
}

// Returns T, or (not `always`) a lower bound of T where that already shows dc < kappa T: callers only
// compare dc / (kappa T) with 1, and the margin pass (`always`) gets the exact value.
double FaceUnits::threshold_after(int i, int j, double f_t, double c, double dc, bool always) {
  // p >= tau  <=>  dc >= kappa T, with T the smaller of the thresholds at f0 and f(t) (Eq. 15).
  UnitLight& x = unit(i, j);
  const bool known = !std::isnan(x.T0);  // fixed light, or computed before
  if (!known && !always && x.c0 > 0.0) {
    // Light sets: the regularity r0 (a least-squares fit over the face's neighbourhood under this
    // light) is the costly part of T. T is monotone in the masking slope s(r), which lies between
    // s_lo and s_hi whatever r0: the smaller of T at both ends, at f0 and f(t), bounds T from below,
    // and a change below kappa times that bound cannot reach tau (Eqs. 13-15).
    const double T_lo = sh_.threshold_any_regularity(ctx_, x.c0, initial_frequency(i, j), f_t);
    if (dc < sh_.kappa * T_lo) return T_lo;
  }
  double T = initial_threshold(i, j);
  if ((dc < sh_.kappa * T || always) && c > 0.0) {
    const double r0 = x.c0 > 0.0 ? regularity_under(i, j) : 0.0;  // dis(0, r) = 1 for every r
    T = std::min(T, face_threshold(ctx_, x.c0, r0, f_t));
  }
  return T;
}

double FaceUnits::evaluate(int j, bool margin, std::int32_t* face, bool* dark) {
  if (point_) return evaluate_point(j, margin, face, dark);
  const double kappa = sh_.kappa;
  const double t = step_.t;
  const Eigen::Vector3d& l = lights_.dirs[static_cast<std::size_t>(j)];
  auto skip = [&](int i, bool d) { return ignored(i, d); };
  return select(j, margin, static_cast<int>(faces_.size()), face, dark, skip, [&](int i, UnitLight& x, double floor) {
    Outcome o;
    FaceAnchor& xa = anchor(i, j);
    if (sh_.bounded) {
      const Face& f0 = faces_[static_cast<std::size_t>(i)];
      if (!x.anchored)
        anchor_face(x, xa, f0.N0, x.y_max0, true, x.degenerate, l, 0.0);
      else if (floor >= 1.0 && std::fabs(t - xa.anchor_t) < xa.silent)
        return o;
      const Rotation r = rotation_from(f0, xa.anchor_t, xa.rho_anchor, t);
      if (!r.unbounded && contrast_change_bound(ctx_, x, xa, r, f0, t) < floor * kappa * x.T_lb) {
        // The box grows with the distance from the anchor: silent at every step at most as far (the margin
        // pass's floor may pass 1, when the box shows less than kappa T_lb).
        if (floor <= 1.0) xa.silent = std::max(xa.silent, std::fabs(t - xa.anchor_t));
        return o;
      }
    }
    if (sh_.bounded && ctx_.scene.shading == Shading::Smooth) {
      // Before shading the face exactly: its darkest cosine is its smallest vertex cosine, and its
      // brightest lies between the largest, vc_max, and vc_max / rho, rho^2 the smallest dot product of
      // its normals (n(b) · l = N b · l / |N b|, |N b| >= rho): if that range keeps the contrast change
      // below the bound, the face is skipped and anchored with the upper end (1e-9 of margin for the
      // rounding of the exact shading).
      const Face& fn = face_at_step(i);
      const Eigen::Vector3d vc = fn.N.transpose() * l;
      double min_dot = 1.0;
      for (int k = 0; k < 3; ++k) min_dot = std::min(min_dot, fn.N.col(k).dot(fn.N.col((k + 1) % 3)));
      const double vc_max = vc.maxCoeff();
      if (min_dot > 0.0) {
        const double y_min = std::max(0.0, vc.minCoeff());
        const double M_lo = std::max(0.0, vc_max) * (1.0 - 1e-9);
        const double M_hi = vc_max > 0.0 ? std::min(1.0, vc_max / std::sqrt(min_dot) * (1.0 + 1e-9)) : 0.0;
        const double dc_hi = std::max(michelson(M_hi, std::max(0.0, y_min * (1.0 - 1e-9)), ctx_.black) - x.c0,
                                      x.c0 - michelson(M_lo, std::min(M_lo, y_min * (1.0 + 1e-9)), ctx_.black));
        if (dc_hi < floor * kappa * x.T_lb) {
          anchor_face(x, xa, fn.N, M_hi, false, false, l, t);
          return o;
        }
      }
    }
    const Face& fc = sh_.bounded ? prepared_at_step(i) : face_at_step(i);  // unbounded: no prepared normals
    if (sh_.bounded && fc.prepared.hemisphere) {
      // The two cosines first (where they lie is needed only for the frequency, past the bound).
      FaceExtremes ec;
      extremes_exact_cosines(fc.prepared, l, &ec.y_max, &ec.y_min);
      anchor_face(x, xa, fc.N, ec.y_max, true, false, l, t);  // the new anchor
      const double dc = std::fabs(contrast_of(ctx_, ec) - x.c0);
      if (ctx_.scene.shading == Shading::Smooth)
        xa.silent = silent_radius(faces_[static_cast<std::size_t>(i)], x, xa, ec.y_max + ec.y_min + 2.0 * ctx_.black,
                                  dc, kappa);
      if (dc == 0.0 || dc < floor * kappa * x.T_lb) return o;
    }
    const FaceExtremes e = sh_.bounded
                               ? extremes_exact(fc.prepared, l)
                               : extremes(lights_.lights[static_cast<std::size_t>(j)], ctx_.scene.method, fc.N, fc.P);
    if (sh_.bounded && !fc.prepared.hemisphere)
      anchor_face(x, xa, fc.N, e.y_max, true, e.degenerate, l, t);  // the new anchor
    return exact_outcome(i, j, fc, e, x, floor, margin);
  });
}

Outcome FaceUnits::exact_outcome(int i, int j, const Face& fc, const FaceExtremes& e, const UnitLight& x, double floor,
                                 bool margin) {
  Outcome o;
  const double kappa = sh_.kappa;
  const double c = contrast_of(ctx_, e);
  o.dc = std::fabs(c - x.c0);
  if (o.dc == 0.0 || o.dc < floor * kappa * x.T_lb) return o;
  o.T = threshold_after(i, j, frequency_after(fc, e, c), c, o.dc, margin);
  o.evaluated = true;
  o.ratio = o.dc / (kappa * o.T);
  o.face = fc.id;
  return o;
}

std::unique_ptr<Units> make_face_units(const FastShared& shared, const Step& step, const VertexLights& lights) {
  return std::make_unique<FaceUnits>(shared, step, lights);
}

}  // namespace jndmesh::detail
