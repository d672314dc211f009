#include "jndmesh/light_set.hpp"

#include <algorithm>
#include <cmath>

namespace jndmesh {

namespace detail {

double orientation_sign(const Eigen::Vector3d& n) {
  int m = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(n[i]) > std::fabs(n[m])) m = i;
  return n[m] < 0 ? -1.0 : 1.0;
}

LightSetSampler::LightSetSampler(const LightSet& lights) {
  if (std::holds_alternative<std::monostate>(lights)) return;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));  // golden angle
  const auto* band = std::get_if<GrazingBandLights>(&lights);
  const int count = band ? band->n : std::get<HemisphereLights>(lights).n;
  for (int i = 0; i < count; ++i) {
    cos_azimuth_.push_back(std::cos(golden * i));
    sin_azimuth_.push_back(std::sin(golden * i));
    if (band) {
      band_fraction_.push_back(band->lo + (band->hi - band->lo) * (i + 0.5) / band->n);
    } else {  // spherical Fibonacci: the polar angles do not depend on the vertex
      const double polar = std::acos(1.0 - (i + 0.5) / count);
      cos_polar_.push_back(std::cos(polar));
      sin_polar_.push_back(std::sin(polar));
    }
  }
}

void LightSetSampler::directions(const Eigen::Vector3d& n, double reference_angle,
                                 std::vector<Eigen::Vector3d>& out) const {
  out.clear();
  if (cos_azimuth_.empty()) return;
  // A tangent frame from the axis least aligned with n (deterministic), odd in n: t1 and t2 both change
  // sign with n (t2 through the sign of n's largest component), so the set around -n is exactly the
  // negation of the set around n and a mesh with reversed winding gets the same thresholds (Lambert's
  // max(0, n · l) is unchanged when both flip). A right-handed frame cannot be odd in n.
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::fabs(n[i]) < std::fabs(n[k])) k = i;
  const Eigen::Vector3d t1 = n.cross(Eigen::Vector3d::Unit(k)).normalized();
  const Eigen::Vector3d t2 = orientation_sign(n) * n.cross(t1);
  const double phi_max = std::max(0.0, M_PI / 2 - reference_angle);
  for (std::size_t i = 0; i < cos_azimuth_.size(); ++i) {
    double cp, sp;
    if (band_fraction_.empty()) {
      cp = cos_polar_[i], sp = sin_polar_[i];
    } else {
      const double polar = phi_max * band_fraction_[i];
      cp = std::cos(polar), sp = std::sin(polar);
    }
    out.emplace_back(cp * n + sp * (cos_azimuth_[i] * t1 + sin_azimuth_[i] * t2));
  }
}

}  // namespace detail

std::vector<Eigen::Vector3d> light_directions(const LightSet& lights, const Eigen::Vector3d& n,
                                              double reference_angle) {
  std::vector<Eigen::Vector3d> out;
  detail::LightSetSampler(lights).directions(n, reference_angle, out);
  return out;
}

std::vector<Eigen::Vector3d> refinement_directions(const Eigen::Vector3d& n, const Eigen::Vector3d& best, int n_set,
                                                   int refine) {
  std::vector<Eigen::Vector3d> out;
  if (refine <= 0 || n_set <= 0) return out;
  // The rotation's sense flips with n, so that the refinement of a mesh with reversed winding is the
  // negation of this one, light for light.
  const double along = best.dot(n);
  const Eigen::Vector3d radial = best - along * n, side = detail::orientation_sign(n) * n.cross(best);
  const double step = 2.0 * M_PI / (static_cast<double>(n_set) * refine);
  for (int j = 1; j <= refine / 2; ++j)
    for (const int sgn : {1, -1}) {
      const double a = sgn * j * step;
      out.emplace_back(along * n + std::cos(a) * radial + std::sin(a) * side);
    }
  return out;
}

// The grazing band's reference angle (docs/model.md, "Agreement with the paper"): with phi_max = pi/2
// minus it, no light of the band reaches the horizon of a two-ring vertex normal, so the terminator
// stays out of the two-ring, as MODEL_NOTES §7's reason for the band requires. The predecessor's mean
// angle to the incident face normals let it in: a light that barely lit one corner of a two-ring face
// gave a threshold a hundred times below its neighbours' in azimuth, and the minimum over n lights
// kept falling as n grew (median -25 to -30 % from 64 to 256 lights on lion_vase_2502 and bimba_2502).
double band_reference_angle(const Mesh& mesh, std::int32_t v) {
  const auto VN = mesh.vertex_normals();
  const auto& F = mesh.faces();
  const Eigen::Vector3d n = VN.row(v).transpose();
  double smallest = 1.0;  // cosine
  for (const std::int32_t g : mesh.two_ring_faces()[static_cast<std::size_t>(v)])
    for (int k = 0; k < 3; ++k) smallest = std::min(smallest, n.dot(VN.row(F(g, k)).transpose()));
  return std::acos(std::clamp(smallest, -1.0, 1.0));
}

}  // namespace jndmesh
