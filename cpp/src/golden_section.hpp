// Golden-section search for the maximum of a unimodal function on an interval (internal helper of
// the CSF peak and the point-light edge searches).
#pragma once

#include <cmath>

namespace jndmesh::detail {

/// Maximum of h on [a, b], to an interval width of `tolerance`; returns h's value, and its argument
/// in `best_t`.
template <class H>
double golden_max(const H& h, double a, double b, double tolerance, double& best_t) {
  const double r = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = b - r * (b - a), x2 = a + r * (b - a);
  double f1 = h(x1), f2 = h(x2);
  for (int it = 0; it < 200 && b - a > tolerance; ++it) {
    if (f1 < f2) {
      a = x1, x1 = x2, f1 = f2, x2 = a + r * (b - a), f2 = h(x2);
    } else {
      b = x2, x2 = x1, f2 = f1, x1 = b - r * (b - a), f1 = h(x1);
    }
  }
  best_t = f1 > f2 ? x1 : x2;
  return f1 > f2 ? f1 : f2;
}

}  // namespace jndmesh::detail
