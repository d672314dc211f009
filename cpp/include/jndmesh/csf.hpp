// Contrast sensitivity functions. Barten's model as fitted by the paper (Eq. 9, MODEL_NOTES §4):
//   csf(f, l) = A(l) f exp(-B(l) f) sqrt(1 + c exp(B(l) f)),
//   A(l) = a0 (1 + 0.7 / l)^(-a1),  B(l) = b0 (1 + 100 / l)^(+b1),
// f in cycles per degree, l the global luminance in cd/m². The flat-shaded predecessor's CSF
// (MODEL_NOTES §8) has no luminance term.
#pragma once

#include "jndmesh/scene.hpp"

namespace jndmesh {

/// Barten CSF (Eq. 9): sensitivity (1 / threshold contrast) at frequency f (cpd), luminance l (cd/m²).
double csf(double f, double l, const BartenCSF& p = {});

/// The Barten CSF at one fixed luminance: A(l) and B(l) computed once (a scene has one global
/// luminance, so analyze evaluates the CSF of every face with the same A and B).
struct BartenAtLuminance {
  double A, B, c;
  BartenAtLuminance(double l, const BartenCSF& p = {});
  double operator()(double f) const;
};

/// The flat-shaded predecessor's CSF (MODEL_NOTES §8).
double csf_flat(double f, const SakrisonCSF& p = {});

/// Frequency (cpd) at which csf(., l) peaks, and the peak sensitivity (golden-section search on
/// [0.1, 30] cpd, to 1e-10 relative). Used to check the fitted model against MODEL_NOTES §4.
struct CSFPeak {
  double frequency;
  double sensitivity;
};
CSFPeak csf_peak(double l, const BartenCSF& p = {});

}  // namespace jndmesh
