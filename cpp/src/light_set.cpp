#include "jndmesh/light_set.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/LU>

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

namespace {

// The point of the convex hull of `pts` nearest the origin, as barycentric weights over `pts` (at most
// three nonzero, unless the origin is inside a tetrahedron of them: then all four weights, nearest point
// the origin itself). Tries every face of the small simplex: the nearest point of a hull lies inside one
// face, where it is that face's affine projection of the origin with positive weights.
std::vector<double> nearest_hull_weights(const std::vector<Eigen::Vector3d>& pts) {
  const std::size_t k = pts.size();
  std::vector<double> best(k, 0.0);
  if (k == 4) {  // the origin inside the tetrahedron?
    Eigen::Matrix3d E;
    E << pts[1] - pts[0], pts[2] - pts[0], pts[3] - pts[0];
    const Eigen::Vector3d st = E.fullPivLu().solve(-pts[0]);
    const double w0 = 1.0 - st.sum();
    if (std::fabs(E.determinant()) > 1e-18 && w0 >= 0 && (st.array() >= 0).all()) return {w0, st[0], st[1], st[2]};
  }
  double best_norm = std::numeric_limits<double>::infinity();
  for (unsigned mask = 1; mask < (1u << k); ++mask) {
    std::vector<std::size_t> idx;
    for (std::size_t i = 0; i < k; ++i)
      if (mask & (1u << i)) idx.push_back(i);
    if (idx.size() > 3) continue;
    std::vector<double> w(idx.size(), 1.0);
    const Eigen::Vector3d& a = pts[idx[0]];
    if (idx.size() == 2) {
      const Eigen::Vector3d e = pts[idx[1]] - a;
      const double ee = e.squaredNorm();
      if (ee <= 0) continue;
      w[1] = -a.dot(e) / ee, w[0] = 1.0 - w[1];
    } else if (idx.size() == 3) {
      const Eigen::Vector3d e1 = pts[idx[1]] - a, e2 = pts[idx[2]] - a;
      const double g11 = e1.squaredNorm(), g12 = e1.dot(e2), g22 = e2.squaredNorm();
      const double det = g11 * g22 - g12 * g12;
      if (det <= 1e-18 * g11 * g22) continue;
      const double r1 = -a.dot(e1), r2 = -a.dot(e2);
      w[1] = (r1 * g22 - r2 * g12) / det, w[2] = (g11 * r2 - g12 * r1) / det, w[0] = 1.0 - w[1] - w[2];
    }
    if (std::any_of(w.begin(), w.end(), [](double x) { return x < 0; })) continue;
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    for (std::size_t j = 0; j < idx.size(); ++j) x += w[j] * pts[idx[j]];
    if (x.squaredNorm() < best_norm) {
      best_norm = x.squaredNorm();
      std::fill(best.begin(), best.end(), 0.0);
      for (std::size_t j = 0; j < idx.size(); ++j) best[idx[j]] = w[j];
    }
  }
  return best;
}

}  // namespace

// Where the two-ring's normals spread a right angle or more from the vertex normal, the band around it is
// empty (phi_max = 0: all its lights along the normal, a headlight) and its threshold can saturate at the cap
// on a fold or a needle (docs/model.md, "Agreement with the paper", decision 4). The band's reason holds
// around any axis that sees every two-ring normal within a right angle; the widest band has the axis of
// the smallest cone holding them. While that cone is narrower than a hemisphere, its axis is the direction
// of the point of the normals' convex hull nearest the origin (the centre of their smallest enclosing
// ball, by its dual, and its cosine that point's length), found exactly by
// Gilbert-Johnson-Keerthi: a simplex of at most three normals, its nearest point x, the normal least
// along x added, until none is (the duality gap |x|^2 - min p.x vanishes). Negating every normal
// negates each step exactly, so the axis is odd in the normals (exactly so for a reversed winding that
// keeps each face's first corner, whose face normals negate exactly; other reversals round differently).
BandAxis band_axis(const Mesh& mesh, std::int32_t v) {
  const auto VN = mesh.vertex_normals();
  const auto& F = mesh.faces();
  const Eigen::Vector3d n = VN.row(v).transpose();
  const double around_normal = band_reference_angle(mesh, v);
  if (around_normal < M_PI / 2) return {n, around_normal};
  std::vector<std::int32_t> ids;  // the two-ring's vertices, once each, in index order
  for (const std::int32_t g : mesh.two_ring_faces()[static_cast<std::size_t>(v)])
    for (int k = 0; k < 3; ++k) ids.push_back(F(g, k));
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<std::int32_t> simplex{v};
  Eigen::Vector3d x = n;
  for (int it = 0; it < kBandAxisIterations; ++it) {
    std::int32_t s = ids.front();
    double sx = VN.row(s).dot(x);
    for (const std::int32_t i : ids) {
      const double d = VN.row(i).dot(x);
      if (d < sx) sx = d, s = i;
    }
    const double xx = x.squaredNorm();
    // Done when no normal is nearer the origin along x, or the nearest is one the simplex has (by value:
    // vertices of a flat region share a normal, and a twin would only spin the loop).
    if (xx - sx <= 1e-12 * xx ||
        std::any_of(simplex.begin(), simplex.end(), [&](std::int32_t i) { return VN.row(i) == VN.row(s); }))
      break;
    simplex.push_back(s);
    std::vector<Eigen::Vector3d> pts;
    for (const std::int32_t i : simplex) pts.push_back(VN.row(i).transpose());
    const std::vector<double> w = nearest_hull_weights(pts);
    // The origin in the hull: no open hemisphere holds the normals, and no band keeps the two-ring lit.
    if (simplex.size() == 4 && std::all_of(w.begin(), w.end(), [](double c) { return c > 0; }))
      return {n, around_normal};
    x.setZero();
    std::vector<std::int32_t> kept;
    for (std::size_t j = 0; j < simplex.size(); ++j)
      if (w[j] > 0) x += w[j] * pts[j], kept.push_back(simplex[j]);
    simplex = kept;
  }
  if (x.norm() < 1e-9) return {n, around_normal};
  const Eigen::Vector3d c = x.normalized();
  double smallest = 1.0;  // cosine
  for (const std::int32_t i : ids) smallest = std::min(smallest, c.dot(VN.row(i).transpose()));
  const double angle = std::acos(std::clamp(smallest, -1.0, 1.0));
  // A nonzero nearest point gives a cone below a right angle in exact arithmetic; this guards against
  // rounding and the iteration cap: then the normal's headlight, as before.
  return angle < M_PI / 2 ? BandAxis{c, angle} : BandAxis{n, around_normal};
}

}  // namespace jndmesh
