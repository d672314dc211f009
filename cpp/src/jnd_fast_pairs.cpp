// The fast search's edge-pair units (flat shading, MODEL_NOTES §8): see jnd_fast_pairs.hpp.
#include "jnd_fast_pairs.hpp"

#include <algorithm>
#include <cmath>

#include "jnd_kernels.hpp"
#include "jndmesh/csf.hpp"
#include "jndmesh/frequency.hpp"

namespace jndmesh::detail {

PairUnits::PairUnits(const FastShared& shared, const Step& step, const VertexLights& lights)
    : Units(shared.ctx, step, lights),
      sh_(shared),
      mesh_(shared.ctx.mesh),
      scan_all_(!shared.fixed_light && shared.bounded) {}

void PairUnits::setup(bool) {
  const std::int32_t v = step_.v;
  const Eigen::Vector3d& u = step_.u;
  const auto V = mesh_.vertices();
  const auto FN = mesh_.face_normals();
  const auto& F = mesh_.faces();
  const std::size_t nL = lights_.size();
  pairs_.clear();
  // The faces are written over the previous vertex's, then the vector cut to the count.
  std::size_t count = 0;
  auto add_face = [&](std::int32_t g) {
    for (std::size_t i = 0; i < count; ++i)
      if (faces_[i].id == g) return static_cast<int>(i);
    if (count == faces_.size()) faces_.emplace_back();
    FlatFace& fc = faces_[count++];
    fc.id = g;
    fc.step = 0;
    fc.corner_v = -1;
    fc.A.setZero(), fc.B.setZero(), fc.Q = 0.0;
    fc.n = FN.row(g).transpose();
    for (int k = 0; k < 3; ++k) fc.P0.col(k) = V.row(F(g, k)).transpose();
    for (int k = 0; k < 3; ++k)
      if (F(g, k) == v) {
        fc.corner_v = static_cast<std::int8_t>(k);
        fc.A = (fc.P0.col(1) - fc.P0.col(0)).cross(fc.P0.col(2) - fc.P0.col(0));
        fc.B = u.cross(fc.P0.col((k + 1) % 3) - fc.P0.col((k + 2) % 3));
        const double an = fc.A.norm();
        fc.Q = an > 0 ? fc.B.norm() / an : kInf;
      }
    return static_cast<int>(count - 1);
  };
  affected_edges(mesh_, v, edges_);  // the reference's order
  for (const EdgeFaces& e : edges_) {
    Pair p{add_face(e.f), add_face(e.g), e.opp_f, e.opp_g, 0.0};
    p.freq0 = spatial_frequency(V.row(p.opp_f).transpose(), V.row(p.opp_g).transpose(), ctx_.view);
    p.moves = p.opp_f == v || p.opp_g == v;
    pairs_.push_back(p);
  }
  faces_.resize(count);
  light_bound_.assign(nL, kInf);
  for (Pair& p : pairs_) p.S0 = csf_flat(p.freq0, ctx_.scene.flat_csf);
  if (scan_all_) return setup_lights();
  units_.assign(pairs_.size() * nL, UnitLight{});
  const bool point = !sh_.bounded;
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    const Pair& p = pairs_[i];
    const FlatFace &ff = faces_[static_cast<std::size_t>(p.f)], &fg = faces_[static_cast<std::size_t>(p.g)];
    const double Q = std::max(ff.Q, fg.Q);
    // A pattern that does not move keeps its frequency, so its threshold is T(c0, f0) at every step:
    // bounded by max(1, k1 (k2 c0 S0)^s) / S0 at its own CSF value S0 instead of the largest one.
    const DalyMasking& dm = ctx_.scene.flat_masking;
    for (std::size_t j = 0; j < nL; ++j) {
      UnitLight& x = unit(static_cast<int>(i), static_cast<int>(j));
      const Eigen::Vector3d& l = lights_.dirs[j];
      const double cos_f = point ? 0.0 : ff.n.dot(l), cos_g = point ? 0.0 : fg.n.dot(l);
      const double y1 =
          point ? flat_shade(lights_.lights[j], ff.n, ff.P0.rowwise().mean()) : std::clamp(cos_f, 0.0, 1.0);
      const double y2 =
          point ? flat_shade(lights_.lights[j], fg.n, fg.P0.rowwise().mean()) : std::clamp(cos_g, 0.0, 1.0);
      x.c0 = pair_contrast(y1, y2, ctx_.black);
      x.A = y1 + y2 + 2.0 * ctx_.black;
      x.dark = y1 == 0.0 && y2 == 0.0;
      x.T_lb = sh_.bound(x.c0);
      if (!p.moves && p.S0 > 0.0) {
        const double k = dm.s == 1.0 ? dm.k1 * dm.k2 * x.c0 * p.S0 : dm.k1 * std::pow(dm.k2 * x.c0 * p.S0, dm.s);
        x.T_lb = std::max(x.T_lb, std::max(1.0, k) / p.S0 * (1.0 - 1e-12));
      }
      if (!sh_.bounded || !std::isfinite(Q)) {
        x.t_lb = 0.0;
      } else {
        const double delta = smooth_critical_change(x.A, sh_.kappa * x.T_lb);
        x.t_lb = delta >= 2.0 ? kInf : smallest_displacement(Q, 1.0, false, sin_of_chord(delta));
        // Two dark faces stay dark until one of them turns past the terminator.
        if (x.dark && cos_f < 0.0 && cos_g < 0.0)
          x.t_lb = std::max(x.t_lb, std::min(smallest_displacement(ff.Q, 1.0, false, -std::max(cos_f, -1.0)),
                                             smallest_displacement(fg.Q, 1.0, false, -std::max(cos_g, -1.0))));
      }
      light_bound_[j] = std::min(light_bound_[j], x.t_lb);
    }
  }
}

// The same values as setup's unit loop, each pair's lights in loops that vectorize (the face cosines, the
// contrasts, the silence bounds), into the arrays.
void PairUnits::setup_lights() {
  const std::size_t nL = lights_.size(), n = pairs_.size() * nL;
  const double black = ctx_.black;  // in a local: a member read in the loops below would keep them scalar
  const DalyMasking& dm = ctx_.scene.flat_masking;
  const bool ignore_dark = ctx_.options.dark_faces == DarkFaces::Ignore;
  SetState& st = set_;
  FaceArrays& fa = arrays_;
  st.c0.resize(n), st.kT.resize(n), st.t_lb.resize(n);
  st.T_lb.resize(n), st.dark.resize(n);
  st.T0.assign(n, kNaN);
  scratch_.A.resize(nL);
  fa.cos.resize(faces_.size() * nL);
  const double *lx = lights_.x.data(), *ly = lights_.y.data(), *lz = lights_.z.data();
  for (std::size_t f = 0; f < faces_.size(); ++f) {  // n · l as Eigen's dot sums it
    const Eigen::Vector3d& fn = faces_[f].n;
    face_cosines(nL, fn[0], fn[1], fn[2], lx, ly, lz, false, &fa.cos[f * nL]);
  }
  double* A = scratch_.A.data();
  const std::size_t nP = pairs_.size();
  fa.nx.resize(faces_.size()), fa.ny.resize(faces_.size()), fa.nz.resize(faces_.size());
  for (std::size_t f = 0; f < faces_.size(); ++f)
    fa.nx[f] = faces_[f].n[0], fa.ny[f] = faces_[f].n[1], fa.nz[f] = faces_[f].n[2];
  fa.pair_f.resize(nP), fa.pair_g.resize(nP);
  for (std::size_t i = 0; i < nP; ++i) fa.pair_f[i] = pairs_[i].f, fa.pair_g[i] = pairs_[i].g;
  st.lm_c0.resize(n), st.lm_kT.resize(n), st.lm_t_lb.resize(n);
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    const Pair& p = pairs_[i];
    const FlatFace &ff = faces_[static_cast<std::size_t>(p.f)], &fg = faces_[static_cast<std::size_t>(p.g)];
    const double Q = std::max(ff.Q, fg.Q), Qf = ff.Q, Qg = fg.Q;
    const double* cf = &fa.cos[static_cast<std::size_t>(p.f) * nL];
    const double* cg = &fa.cos[static_cast<std::size_t>(p.g) * nL];
    double *c0 = &st.c0[i * nL], *kT = &st.kT[i * nL], *t_lb = &st.t_lb[i * nL], *T_lb = &st.T_lb[i * nL];
    unsigned char* dark = &st.dark[i * nL];
    flat_pair_state(nL, cf, cg, black, sh_.bound.value.data(), sh_.bound.n, c0, A, T_lb);
    // See setup: the bound at the pattern's own CSF value where it does not move, then t_lb.
    const bool own = !p.moves && p.S0 > 0.0 && dm.s == 1.0;
    const double k12 = dm.k1 * dm.k2, S0 = p.S0;
    if (!p.moves && p.S0 > 0.0 && dm.s != 1.0)
      for (std::size_t j = 0; j < nL; ++j)
        T_lb[j] = std::max(T_lb[j], std::max(1.0, dm.k1 * std::pow(dm.k2 * c0[j] * S0, dm.s)) / S0 * (1.0 - 1e-12));
    flat_silence_bounds(nL, c0, A, cf, cg, own, k12, S0, sh_.kappa, Q, Qf, Qg, T_lb, kT, t_lb);
    double* bound = light_bound_.data();
    for (std::size_t j = 0; j < nL; ++j) {
      dark[j] = !(cf[j] > 0.0) & !(cg[j] > 0.0);  // y1 == 0 and y2 == 0
      bound[j] = t_lb[j] < bound[j] ? t_lb[j] : bound[j];
    }
    if (ignore_dark)
      for (std::size_t j = 0; j < nL; ++j) t_lb[j] = dark[j] ? kInf : t_lb[j];
    if (ignored(static_cast<int>(i), false))  // neither face seen by the camera
      for (std::size_t j = 0; j < nL; ++j) t_lb[j] = kInf;
    for (std::size_t j = 0; j < nL; ++j)
      st.lm_c0[j * nP + i] = c0[j], st.lm_kT[j * nP + i] = kT[j], st.lm_t_lb[j * nP + i] = t_lb[j];
  }
}

FlatFace& PairUnits::update_face(FlatFace& fc) {
  fc.step = step_.index;
  if (fc.corner_v >= 0) {  // incident to v: its normal moves
    const Eigen::Vector3d c = fc.A + step_.t * fc.B;
    const double n = c.norm();
    fc.n = n > 0 ? Eigen::Vector3d(c / n) : Eigen::Vector3d::Zero();
  }
  return fc;
}

void PairUnits::on_step() {
  if (!scan_all_) return;
  for (std::size_t f = 0; f < faces_.size(); ++f) {  // every step reads every face (reach, scan): the moving ones now
    if (faces_[f].corner_v < 0) continue;
    const Eigen::Vector3d& n = update_face(faces_[f]).n;
    arrays_.nx[f] = n[0], arrays_.ny[f] = n[1], arrays_.nz[f] = n[2];
  }
}

double PairUnits::threshold_after(int i, double c0, double& T0, double c, double dc, bool always) {
  const Scene& sc = ctx_.scene;
  Pair& p = pairs_[static_cast<std::size_t>(i)];
  // threshold_flat(c0, f) = dis(c0 S) / S with S = csf_flat(f): S depends on the pattern only.
  auto T_at = [&](double S) { return discrimination_flat(c0 * S, sc.flat_masking) / S; };
  if (std::isnan(T0)) T0 = c0 > 0.0 ? T_at(p.S0) : kInf;
  double T = T0;
  // The frequency after the move differs from freq0 only where the pattern moves; otherwise
  // T(c0, f(t)) is T0 itself, except where c0 = 0 leaves T0 undefined.
  if ((dc < sh_.kappa * T || always) && c > 0.0 && (p.moves || !(c0 > 0.0))) {
    if (p.S_step != step_.index) {
      auto position = [&](std::int32_t w) -> Eigen::Vector3d {
        return w == step_.v ? step_.moved : Eigen::Vector3d(mesh_.vertices().row(w).transpose());
      };
      p.S_t = csf_flat(spatial_frequency(position(p.opp_f), position(p.opp_g), ctx_.view), sc.flat_csf);
      p.S_step = step_.index;
    }
    T = std::min(T, T_at(p.S_t));
  }
  return T;
}

void PairUnits::scan(std::vector<double>& reached, std::vector<double>&) {
  const double kappa = sh_.kappa;
  const std::size_t nL = lights_.size();
  std::fill(reached.begin(), reached.end(), 0.0);
  arrays_.cos.resize(faces_.size() * nL);
  const double *lx = lights_.x.data(), *ly = lights_.y.data(), *lz = lights_.z.data();
  for (std::size_t f = 0; f < faces_.size(); ++f) {
    const FlatFace& fc = face_at_step(static_cast<int>(f));
    // flat_shade: clamp(n · l, 0, 1), written out (as Eigen's dot sums it) so that the loop vectorizes.
    face_cosines(nL, fc.n[0], fc.n[1], fc.n[2], lx, ly, lz, true, &arrays_.cos[f * nL]);
  }
  scratch_.c.resize(nL), scratch_.dc.resize(nL), scratch_.pass.resize(nL);
  const double t = step_.t;
  for (int i = 0; i < static_cast<int>(pairs_.size()); ++i) {
    const Pair& p = pairs_[static_cast<std::size_t>(i)];
    const double* yf = &arrays_.cos[static_cast<std::size_t>(p.f) * nL];
    const double* yg = &arrays_.cos[static_cast<std::size_t>(p.g) * nL];
    const std::size_t at = static_cast<std::size_t>(i) * nL;
    const double *kT = &set_.kT[at], *t_lb = &set_.t_lb[at];
    double *c = scratch_.c.data(), *dc = scratch_.dc.data();
    // The pair's contrast change under every light at once, then the lights past their bounds.
    pair_changes(nL, yf, yg, &set_.c0[at], ctx_.black, c, dc);
    if (!scan_candidates(nL, dc, kT, t_lb, t, reached.data(), scratch_.pass.data())) continue;
    for (std::size_t j = 0; j < nL; ++j) {
      if (!scratch_.pass[j]) continue;
      const double ratio = dc[j] / (kappa * threshold_after(i, set_.c0[at + j], set_.T0[at + j], c[j], dc[j], false));
      if (ratio >= 1.0) reached[j] = ratio, hint_[j] = i;
    }
  }
}

double PairUnits::reach(int j) {
  const std::size_t nF = faces_.size(), nP = pairs_.size(), jj = static_cast<std::size_t>(j), at = jj * nP;
  Scratch& s = scratch_;
  s.reach_y.resize(nF), s.reach_c.resize(nP), s.reach_dc.resize(nP), s.reach_pass.resize(nP);
  if (!flat_light_changes(nF, nP, arrays_.nx.data(), arrays_.ny.data(), arrays_.nz.data(), lights_.x[jj], lights_.y[jj],
                          lights_.z[jj], arrays_.pair_f.data(), arrays_.pair_g.data(), &set_.lm_c0[at], &set_.lm_kT[at],
                          &set_.lm_t_lb[at], step_.t, ctx_.black, s.reach_y.data(), s.reach_c.data(), s.reach_dc.data(),
                          s.reach_pass.data()))
    return 0.0;
  // Units::select's reach test, kept in step with it (the first unit from the hint that reaches; the best
  // ratio and its unit otherwise), over the arrays.
  const int n = static_cast<int>(nP), first = hint_[jj];
  double best = 0.0;
  for (int step = 0; step < n; ++step) {
    const int i = first + step < n ? first + step : first + step - n;
    if (!s.reach_pass[static_cast<std::size_t>(i)]) continue;
    const double dc = s.reach_dc[static_cast<std::size_t>(i)], c = s.reach_c[static_cast<std::size_t>(i)];
    const std::size_t u = static_cast<std::size_t>(i) * lights_.size() + jj;
    const double ratio = dc / (sh_.kappa * threshold_after(i, set_.c0[u], set_.T0[u], c, dc, false));
    if (ratio > best) {
      best = ratio, hint_[jj] = i;
      if (ratio >= 1.0) return ratio;
    }
  }
  return best;
}

double PairUnits::evaluate(int j, bool margin, std::int32_t* face, bool* dark) {
  if (scan_all_) {
    if (!margin) return reach(j);
    // The final evaluation (once per vertex): light j's units from the arrays, for select (units_'s
    // other entries are stale under light sets: nothing else reads them).
    const std::size_t nL = lights_.size(), jj = static_cast<std::size_t>(j);
    units_.resize(pairs_.size() * nL);
    for (std::size_t i = 0; i < pairs_.size(); ++i) {
      UnitLight& x = units_[i * nL + jj];
      const std::size_t u = i * nL + jj;
      x.c0 = set_.c0[u], x.T_lb = set_.T_lb[u], x.T0 = set_.T0[u], x.dark = set_.dark[u] != 0;
      x.t_lb = set_.t_lb[u];  // +inf where ignored as dark: select skips those either way
    }
  }
  const double kappa = sh_.kappa;
  const Light& light = lights_.lights[static_cast<std::size_t>(j)];
  const bool point = !std::holds_alternative<DirectionalLight>(light);
  const Eigen::Vector3d& l = lights_.dirs[static_cast<std::size_t>(j)];
  auto shade_after = [&](int fi) {
    const FlatFace& fc = face_at_step(fi);
    if (!point) return std::clamp(fc.n.dot(l), 0.0, 1.0);  // flat_shade with the normalized direction
    Eigen::Matrix3d P = fc.P0;
    if (fc.corner_v >= 0) P.col(fc.corner_v) = step_.moved;
    return fc.n.squaredNorm() > 0 ? flat_shade(light, fc.n, P.rowwise().mean()) : 0.0;
  };
  auto skip = [&](int i, bool d) { return ignored(i, d); };
  // A pair's shading after the move is two dot products with its faces' normals, which each step updates
  // once for every light: an exact evaluation costs less than bounding it, so every unit past its
  // silence bound (t_lb) is evaluated.
  return select(j, margin, static_cast<int>(pairs_.size()), face, dark, skip, [&](int i, UnitLight& x, double floor) {
    Outcome o;
    const Pair& p = pairs_[static_cast<std::size_t>(i)];
    const double y1 = shade_after(p.f), y2 = shade_after(p.g);
    const double c = pair_contrast(y1, y2, ctx_.black);
    o.dc = std::fabs(c - x.c0);
    if (o.dc == 0.0 || o.dc < floor * kappa * x.T_lb) return o;
    o.T = threshold_after(i, x.c0, x.T0, c, o.dc, margin);
    o.evaluated = true;
    o.ratio = o.dc / (kappa * o.T);
    o.face = faces_[static_cast<std::size_t>(p.f)].id;
    return o;
  });
}

std::unique_ptr<Units> make_pair_units(const FastShared& shared, const Step& step, const VertexLights& lights) {
  return std::make_unique<PairUnits>(shared, step, lights);
}

}  // namespace jndmesh::detail
