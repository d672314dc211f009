#include "jndmesh/csf.hpp"

#include <cmath>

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
  // csf(., l) is unimodal on (0, inf): golden-section search for its maximum.
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double a = 0.1, b = 30.0;
  double x1 = b - g * (b - a), x2 = a + g * (b - a);
  double f1 = csf(x1, l, p), f2 = csf(x2, l, p);
  while (b - a > 1e-10 * b) {
    if (f1 < f2) {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + g * (b - a);
      f2 = csf(x2, l, p);
    } else {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - g * (b - a);
      f1 = csf(x1, l, p);
    }
  }
  const double f = 0.5 * (a + b);
  return {f, csf(f, l, p)};
}

}  // namespace jndmesh
