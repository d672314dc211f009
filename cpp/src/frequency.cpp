#include "jndmesh/frequency.hpp"

#include <algorithm>
#include <limits>

namespace jndmesh {

double spatial_frequency(double length, double depth, const ViewGeometry& v) {
  const double n_px = length / v.world_per_pixel(depth);  // real-valued, never truncated
  const double d_ph = n_px / v.ppcm;                      // cm on the display
  const double f = d_ph > 0 ? v.d_1deg / d_ph : std::numeric_limits<double>::infinity();
  return std::min(std::max(f, v.f_min), v.f_nyquist);  // Nyquist wins if the two cross
}

double spatial_frequency(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const ViewGeometry& v) {
  const double depth = (v.camera_position - 0.5 * (a + b)).norm();
  return spatial_frequency((a - b).norm(), depth, v);
}

double cycle_length(double frequency, double depth, const ViewGeometry& v) {
  return (v.ppd / frequency) * v.world_per_pixel(depth);
}

}  // namespace jndmesh
