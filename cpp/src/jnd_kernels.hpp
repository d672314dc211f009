// The fast search's loops over every light of a set, or every flat pair (internal): one arithmetic each,
// vectorized (compiled for AVX2 too, chosen at run time). The single-light path runs them with n = 1.
#pragma once

#include <cstddef>

namespace jndmesh::detail {

void face_cosines(std::size_t nL, double nx, double ny, double nz, const double* __restrict lx,
                  const double* __restrict ly, const double* __restrict lz, bool clamp, double* __restrict y);

void pair_changes(std::size_t nL, const double* __restrict yf, const double* __restrict yg, const double* __restrict c0,
                  double black, double* __restrict c, double* __restrict dc);

bool scan_candidates(std::size_t nL, const double* __restrict dc, const double* __restrict kT,
                     const double* __restrict t_lb, double t, const double* __restrict reached,
                     unsigned char* __restrict pass);

bool flat_light_changes(std::size_t nF, std::size_t nP, const double* __restrict nx, const double* __restrict ny,
                        const double* __restrict nz, double lx, double ly, double lz, const int* __restrict pf,
                        const int* __restrict pg, const double* __restrict c0, const double* __restrict kT,
                        const double* __restrict t_lb, double t, double black, double* __restrict y,
                        double* __restrict c, double* __restrict dc, unsigned char* __restrict pass);

void scan_changes(std::size_t nL, const double* __restrict y_max, const double* __restrict y_min,
                  const double* __restrict c0, double black, double* __restrict dc);

void smooth_silence_bounds(std::size_t nL, const double* __restrict A, const double* __restrict y_max,
                           const double* __restrict vc_max, const double* __restrict T_lb, double kappa, double Q,
                           double rho, double* __restrict t_lb);

void flat_pair_state(std::size_t nL, const double* __restrict cf, const double* __restrict cg, double black,
                     const double* __restrict table, double table_n, double* __restrict c0, double* __restrict A,
                     double* __restrict T_lb);

void flat_silence_bounds(std::size_t nL, const double* __restrict c0, const double* __restrict A,
                         const double* __restrict cf, const double* __restrict cg, bool own, double k12, double S0,
                         double kappa, double Q, double Qf, double Qg, double* __restrict T_lb, double* __restrict kT,
                         double* __restrict t_lb);

}  // namespace jndmesh::detail
