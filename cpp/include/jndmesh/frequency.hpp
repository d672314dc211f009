// Spatial frequency of a face's visual pattern (Eqs. 7-8, MODEL_NOTES §3): the segment from the
// darkest to the brightest point, seen face-on at its distance from the camera, converted to pixels,
// to centimetres on the display, and to cycles per degree (one pattern = one cycle), clamped to
// [f_min, Nyquist].
#pragma once

#include <Eigen/Core>

#include "jndmesh/scene.hpp"

namespace jndmesh {

/// Frequency (cpd) of a pattern of world length `length` whose midpoint is `depth` from the camera.
/// A zero length (or a pattern smaller than two pixels) gives the Nyquist frequency.
double spatial_frequency(double length, double depth, const ViewGeometry& view);

/// Frequency of the pattern between points a and b.
double spatial_frequency(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const ViewGeometry& view);

/// World radius of one cycle at `frequency` cpd, at distance `depth` from the camera (the
/// regularity neighbourhood of MODEL_NOTES §5).
double cycle_length(double frequency, double depth, const ViewGeometry& view);

}  // namespace jndmesh
