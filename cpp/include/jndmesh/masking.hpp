// Contrast discrimination (masking) with visual regularity, the visibility threshold and the detection
// probability (Eqs. 13-15, MODEL_NOTES §6):
//   s(r)   = (1 - δ) - (1 - γ - δ) exp(-10^(β (-log r - ε))),  s(0) = γ (the limit)
//   dis(ĉ, r) = (1 + (k1 (k2 ĉ)^s(r))^b)^(1/b),  ĉ = c · csf(f, l) the normalized contrast
//   T(c, f, l, r) = dis(c · csf(f, l), r) / csf(f, l)
//   p(Δc) = 1 - exp(-(Δc / T)^3.5)
// and the flat-shaded predecessor's masking (MODEL_NOTES §8), without regularity.
#pragma once

#include "jndmesh/scene.hpp"

namespace jndmesh {

/// Masking slope s(r) (Eq. 13); rises from γ at r = 0 towards 1 - δ (r counted at least m.min_regularity).
double masking_slope(double r, const Masking& m = {});

/// Normalized discrimination threshold dis(ĉ, r) (Eq. 13).
double discrimination(double c_normalized, double r, const Masking& m = {});

/// dis(ĉ) at a given masking slope s instead of s(r) (Eq. 13): for bounds over every regularity, since
/// dis is monotone in s (rising where k2 ĉ > 1) and s(r) lies between γ and 1 - δ.
double discrimination_at_slope(double c_normalized, double s, const Masking& m = {});

/// Contrast threshold T (Eq. 14) of a pattern with contrast c, frequency f (cpd), global luminance
/// l (cd/m²) and regularity r.
double threshold(double c, double f, double l, double r, const BartenCSF& csf = {}, const Masking& m = {});

/// Probability of detecting a contrast change dc against the threshold T (Eq. 15).
double detection_probability(double dc, double T, const Psychometric& p = {});

/// The predecessor's discrimination and threshold (MODEL_NOTES §8).
double discrimination_flat(double c_normalized, const DalyMasking& m = {});
double threshold_flat(double c, double f, const SakrisonCSF& csf = {}, const DalyMasking& m = {});

}  // namespace jndmesh
