#include "jnd_kernels.hpp"

#include <algorithm>
#include <cmath>

#include "avx2_clone.hpp"
#include "jnd_bounds.hpp"
#include "jndmesh/contrast.hpp"

namespace jndmesh::detail {

// One face's cosines n · l with every light (summed as Eigen's dot sums them), clamped to [0, 1] as
// flat_shade does where `clamp`.
JNDMESH_AVX2_CLONE
void face_cosines(std::size_t nL, double nx, double ny, double nz, const double* __restrict lx,
                  const double* __restrict ly, const double* __restrict lz, bool clamp, double* __restrict y) {
  if (clamp) {
    for (std::size_t j = 0; j < nL; ++j) {
      const double d = nx * lx[j] + ny * ly[j] + nz * lz[j];
      y[j] = clamp01(d);
    }
  } else {
    for (std::size_t j = 0; j < nL; ++j) y[j] = nx * lx[j] + ny * ly[j] + nz * lz[j];
  }
}

// A flat pair's contrast c and its change |c - c0| under every light, from its faces' shadings.
JNDMESH_AVX2_CLONE
void pair_changes(std::size_t nL, const double* __restrict yf, const double* __restrict yg, const double* __restrict c0,
                  double black, double* __restrict c, double* __restrict dc) {
  for (std::size_t j = 0; j < nL; ++j) {
    c[j] = pair_contrast(yf[j], yg[j], black);
    dc[j] = std::fabs(c[j] - c0[j]);
  }
}

// The scan's test of one unit under every light: past kappa T_lb (dc >= kT, dc != 0), past its silence bound
// (t >= t_lb, which is at least the light's bound) and its light not yet reaching (reached < 1).
// Returns whether any light passes.
JNDMESH_AVX2_CLONE
bool scan_candidates(std::size_t nL, const double* __restrict dc, const double* __restrict kT,
                     const double* __restrict t_lb, double t, const double* __restrict reached,
                     unsigned char* __restrict pass) {
  unsigned char any = 0;
  for (std::size_t j = 0; j < nL; ++j) {
    const unsigned char p = (dc[j] >= kT[j]) & (dc[j] != 0.0) & (t >= t_lb[j]) & (reached[j] < 1.0);
    pass[j] = p;
    any |= p;
  }
  return any != 0;
}

// reach_flat's test of one light over every pair: its faces' shadings (clamp(n · l, 0, 1), summed as Eigen's
// dot sums it), each pair's contrast and its change, and whether it passes the pair's bounds (t >= t_lb, dc != 0,
// dc >= kappa T_lb), with the pairs' values under this light contiguous. Returns whether any passes.
JNDMESH_AVX2_CLONE
bool flat_light_changes(std::size_t nF, std::size_t nP, const double* __restrict nx, const double* __restrict ny,
                        const double* __restrict nz, double lx, double ly, double lz, const int* __restrict pf,
                        const int* __restrict pg, const double* __restrict c0, const double* __restrict kT,
                        const double* __restrict t_lb, double t, double black, double* __restrict y,
                        double* __restrict c, double* __restrict dc, unsigned char* __restrict pass) {
  for (std::size_t f = 0; f < nF; ++f) {
    y[f] = clamp01(nx[f] * lx + ny[f] * ly + nz[f] * lz);
  }
  unsigned char any = 0;
  for (std::size_t i = 0; i < nP; ++i) {
    const double ci = pair_contrast(y[pf[i]], y[pg[i]], black), d = std::fabs(ci - c0[i]);
    c[i] = ci, dc[i] = d;
    const unsigned char p = (t >= t_lb[i]) & (d != 0.0) & (d >= kT[i]);
    pass[i] = p;
    any |= p;
  }
  return any != 0;
}

// One face's contrast change |michelson(y_max, y_min) - c0| under every light.
JNDMESH_AVX2_CLONE
void scan_changes(std::size_t nL, const double* __restrict y_max, const double* __restrict y_min,
                  const double* __restrict c0, double black, double* __restrict dc) {
  for (std::size_t j = 0; j < nL; ++j) dc[j] = std::fabs(michelson(y_max[j], y_min[j], black) - c0[j]);
}

// setup_smooth's silence bounds of one face under every light of a set (smooth shading), given its
// extremes' sum A and brightest cosine y_max before the move, its largest vertex cosine vc_max (where it
// is dark), its normals' rate Q and rho: smallest_displacement as setup_smooth calls it, with a
// multiplication for the division by Q (bounds: their 1e-12 of margin covers the rounding).
JNDMESH_AVX2_CLONE
void smooth_silence_bounds(std::size_t nL, const double* __restrict A, const double* __restrict y_max,
                           const double* __restrict vc_max, const double* __restrict T_lb, double kappa, double Q,
                           double rho, double* __restrict t_lb) {
  const double Qm = (1.0 - 1e-12) / (Q > 0 ? Q : 1.0), Q_add = Q > 0 ? 0.0 : kInf;
  for (std::size_t j = 0; j < nL; ++j) {
    const double delta = smooth_critical_change(A[j], kappa * T_lb[j]);
    const double tl = (delta >= 2.0 ? kInf : vertex_sin_for(rho, sin_of_chord(delta)) * Qm) + Q_add;
    // A dark face: until its brightest normal turns past the terminator (-cos_a).
    const double cos_a = vc_max[j] < -1.0 ? -1.0 : (1.0 < vc_max[j] ? 1.0 : vc_max[j]);
    const double td = vertex_sin_for(rho, -cos_a) * Qm + Q_add;
    const double dark_t = tl < td ? td : tl, unlit = cos_a < 0.0 ? dark_t : tl;
    t_lb[j] = y_max[j] > 0.0 ? tl : unlit;
  }
}

// setup_flat_lights' first loop over one pair's lights: its faces' shadings from their cosines (flat_shade),
// its contrast c0 (michelson), A = y1 + y2 + 2b and the bound T_lb from `table` (BoundTable's lookup).
JNDMESH_AVX2_CLONE
void flat_pair_state(std::size_t nL, const double* __restrict cf, const double* __restrict cg, double black,
                     const double* __restrict table, double table_n, double* __restrict c0, double* __restrict A,
                     double* __restrict T_lb) {
  for (std::size_t j = 0; j < nL; ++j) {
    const double y1 = clamp01(cf[j]), y2 = clamp01(cg[j]), c = pair_contrast(y1, y2, black);
    c0[j] = c;
    A[j] = y1 + y2 + 2.0 * black;
    T_lb[j] = BoundTable::lookup(table, table_n, c);
  }
}

// setup_flat_lights' loop over one pair's lights: T_lb (the pattern's own bound where `own`), kappa T_lb and
// the silence bound t_lb, as setup_flat computes them, dividing by the pair's constants as
// multiplications (bounds: their 1e-12 of margin covers the rounding).
JNDMESH_AVX2_CLONE
void flat_silence_bounds(std::size_t nL, const double* __restrict c0, const double* __restrict A,
                         const double* __restrict cf, const double* __restrict cg, bool own, double k12, double S0,
                         double kappa, double Q, double Qf, double Qg, double* __restrict T_lb, double* __restrict kT,
                         double* __restrict t_lb) {
  const double S0v = S0 > 0.0 ? S0 : 1.0, own_add = own ? 0.0 : -kInf;  // -inf: no own bound
  const double m = 1.0 - 1e-12, S0m = m / S0v, Qm = m / (Q > 0 ? Q : 1.0);
  const double Qfm = m / (Qf > 0 ? Qf : 1.0), Qgm = m / (Qg > 0 ? Qg : 1.0);
  const double f_add = Qf > 0 ? 0.0 : kInf, g_add = Qg > 0 ? 0.0 : kInf;  // a face that does not turn
  for (std::size_t j = 0; j < nL; ++j) {
    double T = T_lb[j];
    const double k = k12 * c0[j] * S0v, o = (1.0 < k ? k : 1.0) * S0m + own_add;
    T = T < o ? o : T;
    T_lb[j] = T;
    const double kt = kappa * T;
    kT[j] = kt;
    const double delta = smooth_critical_change(A[j], kt), sd = sin_of_chord(delta) * Qm;
    double tl = delta >= 2.0 ? kInf : sd;  // smallest_displacement
    // Two dark faces stay dark until one of them turns past the terminator.
    const double af = -(cf[j] < -1.0 ? -1.0 : cf[j]), ag = -(cg[j] < -1.0 ? -1.0 : cg[j]);
    const double df = af * Qfm + f_add, dg = ag * Qgm + g_add;
    const double dd = dg < df ? dg : df, dark_t = tl < dd ? dd : tl;
    const double g_dark = cg[j] < 0.0 ? dark_t : tl;
    t_lb[j] = cf[j] < 0.0 ? g_dark : tl;
  }
  if (!(Q > 0)) std::fill(t_lb, t_lb + nL, kInf);  // neither face turns: the pair never changes
  if (!std::isfinite(Q)) std::fill(t_lb, t_lb + nL, 0.0);
}

}  // namespace jndmesh::detail
