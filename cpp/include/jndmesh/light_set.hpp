// The light sets of the light-independent JND (MODEL_NOTES §7): the directional lights around each
// vertex normal whose minimum threshold is the light-independent one, a grazing band or a hemisphere.
#pragma once

#include <variant>
#include <vector>

#include <Eigen/Core>

#include "jndmesh/mesh.hpp"

namespace jndmesh {

/// The paper's practical light-independent setting (MODEL_NOTES §7): n directional lights around
/// each vertex normal in a near-grazing band, polar angle in [lo, hi] x phi_max; stratified polar
/// angles, golden-angle azimuths (deterministic). phi_max = pi/2 - `band_reference_angle`, the largest
/// angle between the vertex normal and its two-ring's vertex normals, so that no light of the band puts
/// the terminator inside the two-ring (MODEL_NOTES took the mean angle to the incident face normals;
/// docs/model.md, "Agreement with the paper", says why that did not converge). Where that band is empty
/// (the normals spread past a right angle), it is built around `band_axis` instead.
/// `refine` more lights then sharpen the minimum: the best light of the set rotated about the band's axis
/// by j * 2 pi / (n refine), j = +-1 .. +-refine/2 (even; 0: none), their thresholds counted too; the
/// minimum over a finite set otherwise keeps falling as n grows (docs/model.md).
struct GrazingBandLights {
  int n = 64;
  double lo = 0.80, hi = 0.85;
  int refine = 8;
};

/// The most lights a set may hold (validate(JndSettings) refuses more).
constexpr int kMaxLights = 10000;

/// n directional lights on a stratified (spherical Fibonacci) hemisphere around each vertex normal.
struct HemisphereLights {
  int n = 64;
};

/// The lights a threshold is minimized over: the scene's own light, or a set around each vertex.
using LightSet = std::variant<std::monostate, GrazingBandLights, HemisphereLights>;

/// Directions (towards the light, unit) of the light set around unit normal n; `reference_angle` is
/// the vertex's `band_reference_angle` (for the grazing band). The set around -n is exactly the
/// negation of the set around n (a mesh's winding does not change its thresholds).
std::vector<Eigen::Vector3d> light_directions(const LightSet& lights, const Eigen::Vector3d& n, double reference_angle);

/// The largest angle between vertex v's normal and the vertex normals of its two-ring faces (radians).
double band_reference_angle(const Mesh& mesh, std::int32_t v);

/// The axis a vertex's grazing band is built around (unit), and its reference angle: the largest angle
/// between the axis and the vertex normals of the two-ring's faces (phi_max = pi/2 - it).
struct BandAxis {
  Eigen::Vector3d axis;
  double reference_angle;
};

/// Most Gilbert-Johnson-Keerthi steps band_axis takes (each adds one normal; a few suffice).
constexpr int kBandAxisIterations = 64;

/// The grazing band's axis for vertex v: its normal, with `band_reference_angle`, where that angle is
/// below a right angle; otherwise (the band around the normal is empty) the axis of the smallest cone
/// holding the two-ring's vertex normals, with its half-angle, where that cone is narrower (else the
/// normal again). Odd in the normals: a reversed winding negates the axis (docs/model.md, decision 4).
BandAxis band_axis(const Mesh& mesh, std::int32_t v);

/// The refinement lights of a grazing band (GrazingBandLights::refine) around its unit axis n, from the
/// set's best light `best` (unit): rotations of it about n by j * 2 pi / (n_set refine), in the order
/// j = 1, -1, 2, -2, ...; odd in (n, best), as light_directions is.
std::vector<Eigen::Vector3d> refinement_directions(const Eigen::Vector3d& n, const Eigen::Vector3d& best, int n_set,
                                                   int refine);

namespace detail {

// light_directions (MODEL_NOTES §7) with what does not depend on the vertex computed once: the
// azimuths' cosines and sines (golden angle), the band's polar fractions or the hemisphere's polar angles.
class LightSetSampler {
 public:
  explicit LightSetSampler(const LightSet& lights);
  // The set's directions around unit normal n (none for the scene's own light), into `out`.
  void directions(const Eigen::Vector3d& n, double reference_angle, std::vector<Eigen::Vector3d>& out) const;

 private:
  std::vector<double> cos_azimuth_, sin_azimuth_, band_fraction_, cos_polar_, sin_polar_;
};

// -1 or +1: the sign of n's largest component (the first of equals). Frames and rotations built around n
// are multiplied by it where they must be odd in n (a reversed winding flips every normal).
double orientation_sign(const Eigen::Vector3d& n);

}  // namespace detail

}  // namespace jndmesh
