#include "jndmesh/scene.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "jndmesh/csf.hpp"
#include "jndmesh/errors.hpp"
#include "jndmesh/masking.hpp"
#include "jndmesh/mesh.hpp"

namespace jndmesh {

namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidInput("invalid scene: " + what);
}
bool finite3(const Eigen::Vector3d& v) { return v.allFinite(); }
void require_finite_model(const Scene& s);

// Pixels per cm of the display and the length of one degree of visual angle at the viewer's distance:
// their product is the pixels per degree (MODEL_NOTES §2).
double pixels_per_cm(const Display& d) {
  const double w = d.width_px, h = d.height_px;
  return std::sqrt(w * w + h * h) / (d.diagonal_in * 2.54);
}
double degree_length_cm(const Viewer& v) { return v.distance_cm * std::tan(M_PI / 180.0); }  // exactly tan
}  // namespace

// Below a millionth of a cd/m² (a thousand times darker than a moonless night sky) the fitted CSF
// (Eq. 9) underflows and every threshold would come out infinite: such a scene is refused instead of
// answering "invisible" for everything.
void require_global_luminance(const Scene& s, double E) {
  const double l = s.display.peak_luminance * E;
  const BartenCSF& c = s.csf;
  const double A = c.a0 * std::pow(1.0 + 0.7 / l, -c.a1), B = c.b0 * std::pow(1.0 + 100.0 / l, c.b1);
  require(std::isfinite(l) && l >= 1e-6 && std::isfinite(A) && A > 0 && std::isfinite(B) && B > 0,
          "the global luminance peak_luminance x effective energy = " + std::to_string(l) +
              " cd/m² is below 1e-6 cd/m², where the CSF vanishes (nothing would be visible)");
}

double displayed_black(const Display& d, double E) {
  return d.black_scaling == BlackScaling::WithLight ? d.black_luminance * E : d.black_luminance;
}

// E cancels under WithLight: written out, so that a face's contrast is exactly the same at every energy.
double relative_black(const Display& d, double E) {
  return d.black_scaling == BlackScaling::WithLight ? d.black_luminance / d.peak_luminance
                                                    : d.black_luminance / (d.peak_luminance * E);
}

void validate(const Scene& s) {
  const Display& d = s.display;
  require(d.width_px > 0 && d.height_px > 0, "display resolution must be positive");
  require(std::isfinite(d.diagonal_in) && d.diagonal_in > 0, "display diagonal must be positive");
  require(std::isfinite(d.peak_luminance) && d.peak_luminance > 0, "display peak luminance must be positive");
  require(std::isfinite(d.black_luminance) && d.black_luminance >= 0 && d.black_luminance < d.peak_luminance,
          "display black luminance must be in [0, peak luminance)");
  require(std::isfinite(s.viewer.distance_cm) && s.viewer.distance_cm > 0, "viewer distance must be positive");
  require(std::isfinite(s.camera.fov_deg) && s.camera.fov_deg > 0 && s.camera.fov_deg < 180,
          "camera fov must be in (0, 180) degrees");
  if (s.camera.position) require(finite3(*s.camera.position), "camera position must be finite");
  if (s.camera.viewport_height_px) require(*s.camera.viewport_height_px > 0, "viewport height must be positive");
  if (const auto* dl = std::get_if<DirectionalLight>(&s.light)) {
    require(finite3(dl->direction) && dl->direction.norm() > 0, "light direction must be a non-zero finite vector");
    require(std::isfinite(dl->energy) && dl->energy > 0, "light energy must be positive");
  } else {
    const auto& pl = std::get<PointLight>(s.light);
    require(finite3(pl.position), "point light position must be finite");
    require(std::isfinite(pl.energy) && pl.energy > 0, "light energy must be positive");
  }
  require(s.cell_bands >= 1, "cell_bands must be >= 1");
  require(std::isfinite(s.f_min) && s.f_min > 0, "f_min must be positive");
  require(std::isfinite(s.regularity_frequency) && s.regularity_frequency > 0, "regularity_frequency must be positive");
  auto all_finite = [](std::initializer_list<double> xs) {
    for (const double x : xs)
      if (!std::isfinite(x)) return false;
    return true;
  };
  const BartenCSF& c = s.csf;
  require(all_finite({c.a0, c.a1, c.b0, c.b1, c.c}) && c.a0 > 0 && c.b0 > 0 && c.c >= 0,
          "csf parameters must be finite, with a0 > 0, b0 > 0, c >= 0");
  const Masking& m = s.masking;
  require(all_finite({m.k1, m.k2, m.b, m.gamma, m.delta, m.beta, m.epsilon}) && m.k1 > 0 && m.k2 > 0 && m.b > 0,
          "masking parameters must be finite, with k1, k2, b > 0");
  // s(r) runs between gamma and 1 - delta (Eq. 13): a slope <= 0 would mask a zero contrast infinitely
  // (dis(0) = 0^s), and the searches' bounds rely on dis(0) = 1.
  require(m.gamma > 0 && m.delta < 1, "masking slope range [gamma, 1 - delta] must be positive: gamma > 0, delta < 1");
  require(std::isfinite(m.min_regularity) && m.min_regularity >= 0,
          "masking min_regularity must be finite and >= 0, got " + std::to_string(m.min_regularity));
  require(std::isfinite(s.psychometric.exponent) && s.psychometric.exponent > 0,
          "psychometric exponent must be positive");
  // What the computation derives must be finite too (values that pass one by one can overflow together:
  // a viewer 1e300 cm away, a light of energy 1e-320): for a directional light the global luminance and
  // the CSF's factors at it (a point light's depends on the mesh: effective_energy checks it), and
  // below, the pixels per degree and the model's functions over their working range.
  if (const auto* dl = std::get_if<DirectionalLight>(&s.light)) require_global_luminance(s, std::min(dl->energy, 1.0));
  const SakrisonCSF& fc = s.flat_csf;
  require(all_finite({fc.a, fc.f0, fc.p}) && fc.f0 > 0 && fc.p > 0,
          "flat_csf parameters must be finite, with f0, p > 0");
  const DalyMasking& fm = s.flat_masking;
  require(all_finite({fm.k1, fm.k2, fm.s, fm.b}) && fm.k1 > 0 && fm.k2 > 0 && fm.s > 0 && fm.b > 0,
          "flat_masking parameters must be finite and positive");
  require_finite_model(s);
}

namespace {
// Finite parameters can still make what the model computes overflow or vanish: a viewer at 1e30 cm
// (1e28 pixels per degree), a CSF a0 of 1e-320, masking k1 of 1e308 each made every threshold NaN,
// silently. The derived values are checked where the model works: the pixels per degree, and the CSF,
// masking and threshold over the frequencies, contrasts and regularities it meets.
void require_finite_model(const Scene& s) {
  const double ppd = degree_length_cm(s.viewer) * pixels_per_cm(s.display);  // as view_geometry
  require(std::isfinite(ppd) && ppd >= 1e-3 && ppd <= 1e6,
          "the viewer distance and the display give " + std::to_string(ppd) +
              " pixels per degree, outside [1e-3, 1e6] (check distance_cm and the display's size and resolution)");
  // (Not at the Nyquist frequency: far above the peak the CSF rightly underflows to 0, nothing visible.)
  const double l = s.display.peak_luminance;
  for (const double f : {std::min(s.f_min, 1.0), 1.0, 4.0}) {
    const double S = csf(f, l, s.csf);
    require(std::isfinite(S) && S > 0, "the CSF (Eq. 9) is " + std::to_string(S) + " at " + std::to_string(f) +
                                           " cpd: its parameters overflow or vanish");
    for (const double c : {1e-4, 0.5})
      for (const double r : {0.0, 1.0}) {
        const double T = threshold(c, f, l, r, s.csf, s.masking);
        require(std::isfinite(T) && T > 0, "the threshold (Eqs. 13-14) is " + std::to_string(T) + " at contrast " +
                                               std::to_string(c) + ", " + std::to_string(f) + " cpd, regularity " +
                                               std::to_string(r) + ": the masking parameters overflow or vanish");
      }
    const double Tf = threshold_flat(0.5, f, s.flat_csf, s.flat_masking);
    require(std::isfinite(Tf) && Tf > 0, "the flat model's threshold is " + std::to_string(Tf) + " at " +
                                             std::to_string(f) +
                                             " cpd: its CSF or masking parameters overflow or vanish");
  }
}
}  // namespace

ViewGeometry view_geometry(const Scene& s, const Mesh& mesh) {
  ViewGeometry g;
  const BoundingBox& box = mesh.bounding_box();
  g.camera_position =
      s.camera.position ? *s.camera.position : Eigen::Vector3d(box.center() + Eigen::Vector3d(0, 0, box.diagonal()));
  g.tan_half_fov = std::tan(0.5 * s.camera.fov_deg * M_PI / 180.0);
  g.viewport_height_px = s.camera.viewport_height_px ? *s.camera.viewport_height_px : s.display.height_px;
  g.ppcm = pixels_per_cm(s.display);
  g.d_1deg = degree_length_cm(s.viewer);  // exactly tan, not the paper's d π/180
  g.ppd = g.d_1deg * g.ppcm;
  g.f_nyquist = g.ppd / 2.0;
  g.f_min = s.f_min;
  return g;
}

double effective_energy(const Scene& s, const Mesh& mesh, bool* capped) {
  double E = 0.0;
  if (const auto* dl = std::get_if<DirectionalLight>(&s.light)) {
    E = dl->energy;
  } else {
    const auto& pl = std::get<PointLight>(s.light);
    const BoundingBox& box = mesh.bounding_box();
    const double d = (pl.position - box.center()).norm();
    const double D = box.diagonal();
    E = d > 0 ? pl.energy * (D / d) * (D / d) : std::numeric_limits<double>::infinity();  // capped below
  }
  if (capped) *capped = E > 1.0;
  require_global_luminance(s, std::min(E, 1.0));  // a far point light can leave the scene black
  return std::min(E, 1.0);                        // a display cannot exceed its peak
}

Luminance scene_luminance(const Scene& s, const Mesh& mesh) {
  Luminance L;
  L.energy = effective_energy(s, mesh, &L.capped);
  L.global = s.display.peak_luminance * L.energy;
  L.black = displayed_black(s.display, L.energy);
  L.relative_black = relative_black(s.display, L.energy);
  return L;
}

}  // namespace jndmesh
