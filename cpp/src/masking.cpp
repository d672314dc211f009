#include "jndmesh/masking.hpp"

#include <algorithm>
#include <cmath>

#include "jndmesh/csf.hpp"

namespace jndmesh {

namespace {
// The masking function shared by both models: (1 + (k1 (k2 ĉ)^s)^b)^(1/b) (Eq. 13, MODEL_NOTES §8).
double masked(double c_normalized, double s, double k1, double k2, double b) {
  // (k1 x^s)^b = exp(b (ln k1 + s ln x)): one logarithm and one exponential instead of two powers (the
  // JND search evaluates this millions of times). x = 0 gives exp(-inf) = 0 for s > 0 as the powers do,
  // and s = 0 gives x^0 = 1 whatever x (pow's 0^0 = 1; 0 * ln 0 would be NaN).
  const double s_log_x = s == 0.0 ? 0.0 : s * std::log(k2 * c_normalized);
  const double y = std::exp(b * (std::log(k1) + s_log_x));
  return b == 4.0 ? std::sqrt(std::sqrt(1.0 + y)) : std::pow(1.0 + y, 1.0 / b);  // the paper's b = 4
}
}  // namespace

double masking_slope(double r, const Masking& m) {
  // Held at min_regularity: below it the Weibull's cusp at r = 0 (s - gamma grows as r^0.28) makes a
  // face's threshold dip where its regularity residual crosses zero, at isolated light directions.
  r = std::max(r, m.min_regularity);
  if (r <= 0.0) return m.gamma;  // the limit r -> 0: exp(-10^(+inf)) = 0
  const double neg_log_r = m.log_base == LogBase::Natural ? -std::log(r) : -std::log10(r);
  return (1.0 - m.delta) - (1.0 - m.gamma - m.delta) * std::exp(-std::pow(10.0, m.beta * (neg_log_r - m.epsilon)));
}

double discrimination(double c_normalized, double r, const Masking& m) {
  return masked(c_normalized, masking_slope(r, m), m.k1, m.k2, m.b);
}

double discrimination_at_slope(double c_normalized, double s, const Masking& m) {
  return masked(c_normalized, s, m.k1, m.k2, m.b);
}

double threshold(double c, double f, double l, double r, const BartenCSF& csf_params, const Masking& m) {
  const double S = csf(f, l, csf_params);
  return discrimination(c * S, r, m) / S;
}

double detection_probability(double dc, double T, const Psychometric& p) {
  return 1.0 - std::exp(-std::pow(std::fabs(dc) / T, p.exponent));
}

double discrimination_flat(double c_normalized, const DalyMasking& m) {
  return masked(c_normalized, m.s, m.k1, m.k2, m.b);
}

double threshold_flat(double c, double f, const SakrisonCSF& csf_params, const DalyMasking& m) {
  const double S = csf_flat(f, csf_params);
  return discrimination_flat(c * S, m) / S;
}

}  // namespace jndmesh
