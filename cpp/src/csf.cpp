#include "jndmesh/csf.hpp"

#include <cmath>

#include "golden_section.hpp"

namespace jndmesh {

BartenAtLuminance::BartenAtLuminance(double l, const BartenCSF& p)
    : A(p.a0 * std::pow(1.0 + 0.7 / l, -p.a1)), B(p.b0 * std::pow(1.0 + 100.0 / l, p.b1)), c(p.c) {}

double BartenAtLuminance::operator()(double f) const {
  // A f exp(-B f) sqrt(1 + c exp(B f)), written with negative exponents only so that it falls
  // smoothly to 0 at high frequency instead of overflowing (exp(B f) is inf beyond B f = 709).
  const double e = std::exp(-B * f);
  return A * f * std::sqrt(e * e + c * e);
}

double csf(double f, double l, const BartenCSF& p) { return BartenAtLuminance(l, p)(f); }

double csf_flat(double f, const SakrisonCSF& p) { return (1.0 - p.a + f / p.f0) * std::exp(-std::pow(f, p.p)); }

CSFPeak csf_peak(double l, const BartenCSF& p) {
  // csf(., l) is unimodal on (0, inf).
  const BartenAtLuminance S(l, p);
  double f = 0.0;
  const double peak = detail::golden_max(S, 0.1, 30.0, 1e-10 * 30.0, f);
  return {f, peak};
}

}  // namespace jndmesh
