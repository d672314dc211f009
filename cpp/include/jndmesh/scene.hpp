// Viewing conditions and model parameters: plain structs whose default values are the paper's
// experimental setup (MODEL_NOTES §3) and fitted constants (§4-6, §8). This header is the single
// source of these defaults; the Python package reads them from here.
#pragma once

#include <optional>
#include <string>
#include <variant>

#include <Eigen/Core>

namespace jndmesh {

class Mesh;

/// How the effective black follows the light's effective energy E (docs/model.md, "Agreement with the
/// paper", decision 6).
enum class BlackScaling {
  /// L_black · E: a fixed fraction of the lit scene's peak, so that a face's contrast does not depend on
  /// the light's energy, as Eq. 1's does not; the energy acts through the CSF's global luminance (§4).
  WithLight,
  /// L_black whatever the light: a physical display black (MODEL_NOTES §1).
  Fixed,
};

/// The monitor (MODEL_NOTES §1, §3).
struct Display {
  int width_px = 1600;
  int height_px = 1200;
  double diagonal_in = 20.0;
  double peak_luminance = 300.0;  ///< L_peak, cd/m²
  /// L_black, cd/m² (under a light of energy 1, see black_scaling): the effective black, fitted on
  /// Fig. 10a (docs/model.md); 0 gives the paper's contrast.
  double black_luminance = 2.0;
  BlackScaling black_scaling = BlackScaling::WithLight;
};

/// The displayed black, cd/m², under a light of effective energy E (Display::black_scaling).
double displayed_black(const Display& display, double energy);

/// b = displayed_black / (L_peak · E): the black relative to the lit peak, the offset in the Michelson
/// contrast's denominator (MODEL_NOTES §1).
double relative_black(const Display& display, double energy);

/// The observer.
struct Viewer {
  double distance_cm = 50.0;  ///< eye to display
};

/// The virtual camera. Without an explicit position, `fit` places it on the +z axis of the
/// bounding-box centre at one diagonal from it, looking along -z (MODEL_NOTES §3).
struct Camera {
  std::optional<Eigen::Vector3d> position;
  double fov_deg = 60.0;                  ///< vertical field of view
  std::optional<int> viewport_height_px;  ///< default: the display height
};

/// A directional light: `direction` points from the surface towards the light.
struct DirectionalLight {
  Eigen::Vector3d direction = Eigen::Vector3d(0, 0, 1);
  double energy = 1.0;
};

/// A point light at `position`; its effective energy falls off as (D / d)² (MODEL_NOTES §4).
struct PointLight {
  Eigen::Vector3d position = Eigen::Vector3d(0, 0, 0);
  double energy = 1.0;
};

using Light = std::variant<DirectionalLight, PointLight>;

enum class Shading { Smooth, Flat, Cell };
enum class ContrastMethod { Exact, Gnomonic };
enum class LogBase { Natural, Ten };

/// Barten's CSF as fitted by the paper (Eq. 9, MODEL_NOTES §4).
struct BartenCSF {
  double a0 = 125.42, a1 = 0.09, b0 = 0.343, b1 = 0.17, c = 0.19;
};

/// Contrast masking with visual regularity (Eq. 13, MODEL_NOTES §6).
struct Masking {
  double k1 = 0.015, k2 = 392.5, b = 4.0;
  double gamma = 0.63, delta = -0.23, beta = -0.12,
         epsilon = -3.5;  ///< regularity slope s(r), in [gamma, 1 - delta] (> 0)
  LogBase log_base = LogBase::Natural;
  /// Regularities below this count as it in s(r). 0 (the default, MODEL_NOTES §6) follows the Weibull
  /// to its limit s(0) = gamma; exp(-10), the end of Fig. 8's -ln r axis, holds the slope at the most
  /// regular stimulus measured (docs/model.md, "Agreement with the paper").
  double min_regularity = 0.0;
};

/// Detection probability p = 1 - exp(-(Δc / T)^exponent) (Eq. 15).
struct Psychometric {
  double exponent = 3.5;
};

/// The flat-shaded predecessor's CSF (MODEL_NOTES §8): (1 - a + f / f0) exp(-f^p).
struct SakrisonCSF {
  double a = -15.13, f0 = 0.0096, p = 0.64;
};

/// The flat-shaded predecessor's masking (MODEL_NOTES §8), without regularity.
struct DalyMasking {
  double k1 = 0.0078, k2 = 88.29, s = 1.0, b = 4.207;
};

/// Everything the model needs besides the mesh.
struct Scene {
  Display display;
  Viewer viewer;
  Camera camera;
  Light light = DirectionalLight{};
  Shading shading = Shading::Smooth;
  int cell_bands = 4;  ///< K for cell shading
  ContrastMethod method = ContrastMethod::Exact;
  double f_min = 0.5;                 ///< lowest frequency (cpd); the highest is Nyquist
  double regularity_frequency = 3.5;  ///< the regularity neighbourhood is one cycle at this frequency (§5)
  BartenCSF csf;
  Masking masking;
  Psychometric psychometric;
  SakrisonCSF flat_csf;
  DalyMasking flat_masking;
};

/// Throws InvalidInput naming the first field that is out of range (negative distance or
/// luminance, zero direction, fov outside (0, 180), ...).
void validate(const Scene& scene);

/// Derived viewing geometry (MODEL_NOTES §3): what the frequency and regularity computations need.
struct ViewGeometry {
  Eigen::Vector3d camera_position;
  double tan_half_fov = 0.0;
  double viewport_height_px = 0.0;
  double ppcm = 0.0;    ///< display pixels per cm
  double d_1deg = 0.0;  ///< size of one degree on the display (cm): d_eye tan(1°)
  double ppd = 0.0;     ///< pixels per degree
  double f_min = 0.0;
  double f_nyquist = 0.0;
  /// World size of one pixel at depth d: 2 d tan(fov/2) / H.
  double world_per_pixel(double depth) const { return 2.0 * depth * tan_half_fov / viewport_height_px; }
};

/// Throws InvalidInput when the global luminance peak_luminance x E is below 1e-6 cd/m² (or the CSF's
/// factors at it are not finite): the CSF vanishes there and nothing would be visible.
void require_global_luminance(const Scene& scene, double effective_energy);

/// The camera fitted to a mesh when the scene gives no position.
ViewGeometry view_geometry(const Scene& scene, const Mesh& mesh);

/// Effective light energy E (MODEL_NOTES §4): a directional light's energy; a point light's energy
/// times (D / d)², d its distance to the bounding-box centre, D the diagonal; capped at 1.
/// `capped` (optional) tells whether the cap applied.
double effective_energy(const Scene& scene, const Mesh& mesh, bool* capped = nullptr);

/// The scene's luminance levels on a mesh (MODEL_NOTES §1, §4), the ones analyze() records and the
/// JND search and subdivision use.
struct Luminance {
  double energy = 0.0;          ///< E, effective_energy
  bool capped = false;          ///< E was capped at 1
  double global = 0.0;          ///< l = L_peak · E, cd/m²
  double black = 0.0;           ///< the displayed black, cd/m² (displayed_black)
  double relative_black = 0.0;  ///< b = black / l (relative_black)
};
Luminance scene_luminance(const Scene& scene, const Mesh& mesh);

}  // namespace jndmesh
