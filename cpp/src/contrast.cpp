#include "jndmesh/contrast.hpp"

#include "avx2_clone.hpp"
#include "golden_section.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <vector>

namespace jndmesh {

namespace {

const Eigen::Vector3d kCorner[3] = {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, 0, 1)};

// Unclamped cosine between the interpolated normal and the light direction (both normalized);
// 0 where either vanishes.
double cosine(const Eigen::Vector3d& n, const Eigen::Vector3d& l) {
  const double nn = n.norm(), ll = l.norm();
  if (!(nn > 1e-300) || !(ll > 1e-300)) return 0.0;
  return n.dot(l) / (nn * ll);
}

// The normals lie in an open hemisphere (some u has u · n_i > 0 for all i), so that the interpolated
// normal N b never vanishes on the face. Linearly independent normals always do (u solves
// N^T u = 1); coplanar ones do when one of a few candidate directions separates them.
bool in_open_hemisphere(const Eigen::Matrix3d& N) {
  for (int i = 0; i < 3; ++i)
    if (!(N.col(i).squaredNorm() > 0)) return false;
  const double det = N.col(0).dot(N.col(1).cross(N.col(2)));
  if (std::fabs(det) > 1e-12) return true;
  const Eigen::Vector3d candidates[] = {
      N.rowwise().sum(), N.col(0) + N.col(1), N.col(1) + N.col(2), N.col(0) + N.col(2), N.col(0), N.col(1), N.col(2)};
  for (const Eigen::Vector3d& u : candidates)
    if (N.col(0).dot(u) > 0 && N.col(1).dot(u) > 0 && N.col(2).dot(u) > 0) return true;
  return false;
}

// A function of the face's barycentric coordinates, to be searched.
using FaceFn = std::function<double(const Eigen::Vector3d&)>;

// Dense sampling of the face (the fallback for degenerate input): (n + 1)(n + 2) / 2 points.
FaceExtremes sample_extremes(const FaceFn& g, int n = 24) {
  FaceExtremes e;
  e.y_max = -2.0;
  e.y_min = 2.0;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const Eigen::Vector3d b(double(i) / n, double(j) / n, double(n - i - j) / n);
      const double y = g(b);
      if (y > e.y_max) e.y_max = y, e.b_max = b;
      if (y < e.y_min) e.y_min = y, e.b_min = b;
    }
  return e;
}

// If the face is partly unlit, the darkest point is the vertex with the smallest cosine (ties: the
// lowest local index), MODEL_NOTES §2; then both cosines are clamped at 0.
void finish(FaceExtremes& e, const std::array<double, 3>& vertex_cos) {
  if (e.y_min <= 0.0) {
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (vertex_cos[static_cast<std::size_t>(i)] < vertex_cos[static_cast<std::size_t>(k)]) k = i;
    e.b_min = kCorner[k];
  }
  // Cosines in [0, 1]: rounding can put an interpolated normal's cosine 1 ulp above 1, which cell
  // shading would quantize into a band above the top (a spurious contrast).
  e.y_max = std::clamp(e.y_max, 0.0, 1.0);
  e.y_min = std::clamp(e.y_min, 0.0, 1.0);
}

// Local ascent of f(α, β) inside the triangle α, β >= 0, α + β <= 1 from (a, b): Newton steps
// (central-difference derivatives) where the Hessian is negative definite, gradient steps elsewhere;
// a step that would leave the triangle is shortened, and one that does not improve f is halved.
void ascend(const std::function<double(double, double)>& f, double& a, double& b) {
  const double h = 1e-6;
  double fc = f(a, b);
  for (int it = 0; it < 60; ++it) {
    const double fa = f(a + h, b), fA = f(a - h, b), fb = f(a, b + h), fB = f(a, b - h);
    const Eigen::Vector2d grad((fa - fA) / (2 * h), (fb - fB) / (2 * h));
    Eigen::Matrix2d H;
    H(0, 0) = (fa - 2 * fc + fA) / (h * h);
    H(1, 1) = (fb - 2 * fc + fB) / (h * h);
    H(0, 1) = H(1, 0) = (f(a + h, b + h) - f(a + h, b - h) - f(a - h, b + h) + f(a - h, b - h)) / (4 * h * h);
    Eigen::Vector2d step;
    if (H(0, 0) < 0 && H.determinant() > 0) {
      step = -H.ldlt().solve(grad);
    } else {
      const double g = grad.norm();
      if (!(g > 0)) break;
      step = (0.05 / g) * grad;  // a gradient step of 0.05 in barycentric units, shortened below
    }
    bool improved = false;
    for (int k = 0; k < 40; ++k, step *= 0.5) {
      // Keep the step inside the triangle: scale it to the boundary if it crosses it.
      double s = 1.0;
      if (a + step[0] < 0) s = std::min(s, -a / step[0]);
      if (b + step[1] < 0) s = std::min(s, -b / step[1]);
      if (a + b + step.sum() > 1) s = std::min(s, (1 - a - b) / step.sum());
      const double na = a + s * step[0], nb = b + s * step[1];
      const double fn = f(na, nb);
      if (fn > fc) {
        improved = true;
        const double moved = std::hypot(na - a, nb - b);
        a = std::max(0.0, na), b = std::max(0.0, nb), fc = fn;
        if (a + b > 1) b = 1 - a;
        if (moved < 1e-14) it = 60;
        break;
      }
    }
    if (!improved) break;
  }
}

// Maximum of sign * g over the face: vertices, then each edge (sampled, then golden section around
// the best sample), then the interior (local ascent from the best grid point, from the best boundary
// point moved inwards and from the caller's seeds). Returns the value of g (not sign * g) and its
// barycentrics.
double search_max(const FaceFn& g, double sign, Eigen::Vector3d& best_b, int grid,
                  const std::vector<Eigen::Vector3d>& seeds) {
  double best = -3.0;
  auto consider = [&](const Eigen::Vector3d& b) {
    const double v = sign * g(b);
    if (v > best) best = v, best_b = b;
  };
  for (const auto& c : kCorner) consider(c);
  constexpr int kEdgeSamples = 8;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d& p = kCorner[i];
    const Eigen::Vector3d& q = kCorner[(i + 1) % 3];
    auto h = [&](double t) { return sign * g((1 - t) * p + t * q); };
    int k_best = 0;
    double v_best = -3.0;
    for (int k = 0; k <= kEdgeSamples; ++k) {
      const double v = h(double(k) / kEdgeSamples);
      if (v > v_best) v_best = v, k_best = k;
    }
    double t = 0.0;
    detail::golden_max(h, std::max(0.0, double(k_best - 1) / kEdgeSamples),
                       std::min(1.0, double(k_best + 1) / kEdgeSamples), 1e-12, t);
    consider((1 - t) * p + t * q);
  }
  const std::function<double(double, double)> f = [&](double a, double b) {
    return sign * g(Eigen::Vector3d(a, b, 1 - a - b));
  };
  double ga = 1.0 / 3, gb = 1.0 / 3, gv = f(ga, gb);
  for (int i = 1; i < grid; ++i)
    for (int j = 1; i + j < grid; ++j) {
      const double v = f(double(i) / grid, double(j) / grid);
      if (v > gv) gv = v, ga = double(i) / grid, gb = double(j) / grid;
    }
  std::vector<Eigen::Vector3d> starts = {Eigen::Vector3d(ga, gb, 1 - ga - gb),
                                         0.9 * best_b + Eigen::Vector3d::Constant(0.1 / 3)};
  starts.insert(starts.end(), seeds.begin(), seeds.end());
  for (const Eigen::Vector3d& s : starts) {
    double a = s[0], b = s[1];
    ascend(f, a, b);
    consider(Eigen::Vector3d(a, b, std::max(0.0, 1 - a - b)));
  }
  return sign * best;
}

}  // namespace

double shade(const Eigen::Matrix3d& N, const Eigen::Vector3d& b, const Eigen::Vector3d& l) {
  return std::clamp(cosine(N * b, l), 0.0, 1.0);
}

double shade_point(const Eigen::Matrix3d& N, const Eigen::Matrix3d& P, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& light) {
  return std::clamp(cosine(N * b, light - P * b), 0.0, 1.0);
}

PreparedNormals prepare_normals(const Eigen::Matrix3d& N) {
  PreparedNormals p;
  p.N = N;
  p.hemisphere = in_open_hemisphere(N);
  p.c23 = N.col(1).cross(N.col(2));
  p.c31 = N.col(2).cross(N.col(0));
  p.c12 = N.col(0).cross(N.col(1));
  p.det = N.col(0).dot(p.c23);
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    const Eigen::Vector3d ni = N.col(i), nj = N.col(j);
    Eigen::Matrix2d G;
    G << ni.dot(ni), ni.dot(nj), ni.dot(nj), nj.dot(nj);
    const double det = G.determinant();
    p.edge_ok[i] = det > 1e-14 * G(0, 0) * G(1, 1);  // parallel normals: the vertices cover the edge
    p.edge_inverse[i] = p.edge_ok[i] ? Eigen::Matrix2d(G.inverse()) : Eigen::Matrix2d::Zero();
    const Eigen::Matrix2d& I = p.edge_inverse[i];
    p.edges[i] = {I(0, 0), I(0, 1), I(1, 1), ni.squaredNorm(), ni.dot(nj), nj.squaredNorm()};
  }
  const double inv = std::fabs(p.det) > 1e-14 ? 1.0 / p.det : 0.0;
  for (int k = 0; k < 3; ++k) {
    p.inverse[k] = p.c23[k] * inv;
    p.inverse[3 + k] = p.c31[k] * inv;
    p.inverse[6 + k] = p.c12[k] * inv;
  }
  return p;
}

FaceExtremes extremes_exact(const PreparedNormals& p, const Eigen::Vector3d& l) {
  const Eigen::Matrix3d& N = p.N;
  const std::array<double, 3> vc = {N.col(0).dot(l), N.col(1).dot(l), N.col(2).dot(l)};
  if (!p.hemisphere) {
    FaceExtremes e = sample_extremes([&](const Eigen::Vector3d& b) { return cosine(N * b, l); });
    e.degenerate = true;
    finish(e, vc);
    return e;
  }
  FaceExtremes e;
  // Darkest: n · l is smallest at a vertex (MODEL_NOTES §2).
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (vc[static_cast<std::size_t>(i)] < vc[static_cast<std::size_t>(k)]) k = i;
  e.y_min = vc[static_cast<std::size_t>(k)];
  e.b_min = kCorner[k];
  // Brightest: l inside the cone of the normals?
  // Cramer's rule: l = N λ with λ_i = det(N with column i replaced by l) / det(N).
  if (std::fabs(p.det) > 1e-14) {
    const Eigen::Vector3d lambda = Eigen::Vector3d(l.dot(p.c23), l.dot(p.c31), l.dot(p.c12)) / p.det;
    if ((lambda.array() >= 0.0).all() && lambda.sum() > 0) {
      e.y_max = 1.0;
      e.b_max = lambda / lambda.sum();
      finish(e, vc);
      return e;
    }
  }
  // Otherwise on the boundary: the vertices, and the projection of l on each edge's normal plane
  // when it lies between the edge's two normals.
  int kv = 0;
  for (int i = 1; i < 3; ++i)
    if (vc[static_cast<std::size_t>(i)] > vc[static_cast<std::size_t>(kv)]) kv = i;
  e.y_max = vc[static_cast<std::size_t>(kv)];
  e.b_max = kCorner[kv];
  for (int i = 0; i < 3; ++i) {
    if (!p.edge_ok[i]) continue;
    const int j = (i + 1) % 3;
    const Eigen::Vector2d ab =
        p.edge_inverse[i] * Eigen::Vector2d(vc[static_cast<std::size_t>(i)], vc[static_cast<std::size_t>(j)]);
    if (ab[0] < 0 || ab[1] < 0 || ab.sum() <= 0) continue;
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    b[i] = ab[0] / ab.sum();
    b[j] = ab[1] / ab.sum();
    // The cosine of the normalized projection is its length; evaluated at the point instead, so that
    // y_max is always attained (the 2x2 system is ill-conditioned for nearly parallel normals).
    const double c = cosine(N * b, l);
    if (c > e.y_max) {
      e.y_max = c;
      e.b_max = b;
    }
  }
  finish(e, vc);
  return e;
}

FaceExtremes extremes_exact(const Eigen::Matrix3d& N, const Eigen::Vector3d& l) {
  return extremes_exact(prepare_normals(N), l);
}

// The light-set loop below also gets an AVX2 version (avx2_clone.hpp).

namespace {

// The two cosines of extremes_exact for the light (x, y, z), from the prepared numbers: selects on
// doubles rather than branches or std::max, so that a loop over lights vectorizes.
struct Cosines {
  double y_max, y_min;
};
inline Cosines exact_cosines(const Eigen::Matrix3d& N, const double* inv, const PreparedNormals::Edge* edges, double x,
                             double y, double z) {
  auto larger = [](double a, double b) { return a > b ? a : b; };
  auto smaller = [](double a, double b) { return a < b ? a : b; };
  // The cosine at the edge point n_i a + n_j b (a, b >= 0), or -2 where the projection is not between them.
  auto edge = [](const PreparedNormals::Edge& e, double vi, double vj) {
    const double a = e.i00 * vi + e.i01 * vj, b = e.i01 * vi + e.i11 * vj;
    const double num = a * vi + b * vj, den2 = a * a * e.g00 + 2.0 * a * b * e.g01 + b * b * e.g11;
    const bool valid = (a >= 0.0) & (b >= 0.0) & (a + b > 0.0) & (den2 > 0.0);
    const double c = num / std::sqrt(den2 > 0.0 ? den2 : 1.0);
    return valid ? c : -2.0;
  };
  const double v0 = N(0, 0) * x + N(1, 0) * y + N(2, 0) * z, v1 = N(0, 1) * x + N(1, 1) * y + N(2, 1) * z,
               v2 = N(0, 2) * x + N(1, 2) * y + N(2, 2) * z;
  // l = N lambda (Cramer's rule): the light inside the cone of the normals gives Ymax = 1.
  const double l0 = inv[0] * x + inv[1] * y + inv[2] * z, l1 = inv[3] * x + inv[4] * y + inv[5] * z,
               l2 = inv[6] * x + inv[7] * y + inv[8] * z;
  const bool inside = (l0 >= 0.0) & (l1 >= 0.0) & (l2 >= 0.0) & (l0 + l1 + l2 > 0.0);
  const double best = larger(larger(larger(v0, v1), v2),
                             larger(larger(edge(edges[0], v0, v1), edge(edges[1], v1, v2)), edge(edges[2], v2, v0)));
  return {smaller(larger(inside ? 1.0 : best, 0.0), 1.0), smaller(larger(smaller(smaller(v0, v1), v2), 0.0), 1.0)};
}

}  // namespace

JNDMESH_AVX2_CLONE
void extremes_exact_cosines(const PreparedNormals& p, const double* lx, const double* ly, const double* lz,
                            std::size_t n, double* y_max, double* y_min) {
  // Local copies: the loop's stores cannot alias them.
  const Eigen::Matrix3d N = p.N;
  double inv[9];
  for (int i = 0; i < 9; ++i) inv[i] = p.inverse[i];
  const PreparedNormals::Edge edges[3] = {p.edges[0], p.edges[1], p.edges[2]};
  for (std::size_t k = 0; k < n; ++k) {
    const Cosines c = exact_cosines(N, inv, edges, lx[k], ly[k], lz[k]);
    y_max[k] = c.y_max;
    y_min[k] = c.y_min;
  }
}

void extremes_exact_cosines(const PreparedNormals& p, const Eigen::Vector3d& l, double* y_max, double* y_min) {
  const Cosines c = exact_cosines(p.N, p.inverse, p.edges, l[0], l[1], l[2]);
  *y_max = c.y_max;
  *y_min = c.y_min;
}

FaceExtremes extremes_gnomonic(const Eigen::Matrix3d& N, const Eigen::Vector3d& l) {
  const Eigen::Vector3d sum = N.rowwise().sum();
  const Eigen::Vector3d t = sum.norm() > 0 ? Eigen::Vector3d(sum.normalized()) : Eigen::Vector3d::Zero();
  // The projection needs every normal and the light in the open hemisphere around the tangent point
  // (the spherical centroid); elsewhere the exact method answers.
  const double lt = l.dot(t);
  if (!(N.col(0).dot(t) > 0 && N.col(1).dot(t) > 0 && N.col(2).dot(t) > 0) || !(lt > 1e-9)) return extremes_exact(N, l);
  const std::array<double, 3> vc = {N.col(0).dot(l), N.col(1).dot(l), N.col(2).dot(l)};
  // Gnomonic projections onto the plane x · t = 1.
  Eigen::Matrix3d Q;
  for (int i = 0; i < 3; ++i) Q.col(i) = N.col(i) / N.col(i).dot(t);
  const Eigen::Vector3d L = l / lt;
  // Eq. 3: d(α, β)² = |α (q1 - q3) + β (q2 - q3) + (q3 - L)|², minimised over the triangle.
  const Eigen::Vector3d e1 = Q.col(0) - Q.col(2), e2 = Q.col(1) - Q.col(2), r = Q.col(2) - L;
  auto dist2 = [&](const Eigen::Vector3d& w) { return (Q * w - L).squaredNorm(); };
  Eigen::Vector3d w_close;
  Eigen::Matrix2d A;
  A << e1.dot(e1), e1.dot(e2), e1.dot(e2), e2.dot(e2);
  const Eigen::Vector2d ab = A.ldlt().solve(Eigen::Vector2d(-e1.dot(r), -e2.dot(r)));
  if (ab.allFinite() && ab[0] >= 0 && ab[1] >= 0 && ab.sum() <= 1) {
    w_close = Eigen::Vector3d(ab[0], ab[1], 1 - ab.sum());
  } else {
    // The best of the three edges' clamped minima.
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      const Eigen::Vector3d d = Q.col(j) - Q.col(i);
      const double s = d.squaredNorm() > 0 ? std::clamp((L - Q.col(i)).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
      Eigen::Vector3d w = Eigen::Vector3d::Zero();
      w[i] = 1 - s;
      w[j] = s;
      if (dist2(w) < best) best = dist2(w), w_close = w;
    }
  }
  // The farthest point of a convex quadratic over a triangle is a vertex.
  int kf = 0;
  for (int i = 1; i < 3; ++i)
    if (dist2(kCorner[i]) > dist2(kCorner[kf])) kf = i;
  // Planar weights w to face barycentrics: b_i ∝ w_i / (n_i · t).
  Eigen::Vector3d b;
  for (int i = 0; i < 3; ++i) b[i] = w_close[i] / N.col(i).dot(t);
  b /= b.sum();
  FaceExtremes e;
  e.b_max = b;
  e.y_max = cosine(N * b, l);
  e.b_min = kCorner[kf];
  e.y_min = vc[static_cast<std::size_t>(kf)];
  finish(e, vc);
  return e;
}

FaceExtremes extremes_point(const Eigen::Matrix3d& N, const Eigen::Matrix3d& P, const Eigen::Vector3d& light) {
  const FaceFn g = [&](const Eigen::Vector3d& b) { return cosine(N * b, light - P * b); };
  const std::array<double, 3> vc = {g(kCorner[0]), g(kCorner[1]), g(kCorner[2])};
  if (!in_open_hemisphere(N)) {
    FaceExtremes e = sample_extremes(g);
    e.degenerate = true;
    finish(e, vc);
    return e;
  }
  // Seeds for the brightest point: the light's foot on the face's plane (a close light makes a narrow
  // bright spot there) and the exact solution for the light direction at the centroid.
  const Eigen::Vector3d centroid = P.rowwise().mean();
  const Eigen::Vector3d nf = (P.col(1) - P.col(0)).cross(P.col(2) - P.col(0));
  std::vector<Eigen::Vector3d> seeds;
  int grid = 8;
  if (nf.norm() > 0) {
    const Eigen::Vector3d n = nf.normalized();
    const Eigen::Vector3d foot = light - (light - P.col(0)).dot(n) * n;
    Eigen::Matrix<double, 4, 3> A;
    A.topRows<3>() = P;
    A.row(3).setOnes();
    Eigen::Vector4d rhs;
    rhs << foot, 1.0;
    Eigen::Vector3d b = A.colPivHouseholderQr().solve(rhs).cwiseMax(0.0);
    if (b.sum() > 0) seeds.push_back(b / b.sum());
    // A light closer to the plane than twice the face's size: sample the interior more densely.
    const double size =
        std::max({(P.col(1) - P.col(0)).norm(), (P.col(2) - P.col(1)).norm(), (P.col(0) - P.col(2)).norm()});
    if (std::fabs((light - centroid).dot(n)) < 2.0 * size) grid = 24;
  }
  if ((light - centroid).norm() > 0) seeds.push_back(extremes_exact(N, (light - centroid).normalized()).b_max);
  FaceExtremes e;
  e.y_max = search_max(g, +1.0, e.b_max, grid, seeds);
  e.y_min = search_max(g, -1.0, e.b_min, grid, {});
  finish(e, vc);
  return e;
}

FaceExtremes extremes(const Light& light, ContrastMethod method, const Eigen::Matrix3d& N, const Eigen::Matrix3d& P) {
  if (const auto* dl = std::get_if<DirectionalLight>(&light)) {
    const Eigen::Vector3d l = dl->direction.normalized();
    return method == ContrastMethod::Exact ? extremes_exact(N, l) : extremes_gnomonic(N, l);
  }
  return extremes_point(N, P, std::get<PointLight>(light).position);
}

void apply_shading(FaceExtremes& e, Shading shading, int bands) {
  if (shading != Shading::Cell) return;
  e.y_max = cell_quantize(e.y_max, bands);
  e.y_min = cell_quantize(e.y_min, bands);
}

double flat_shade(const Light& light, const Eigen::Vector3d& n, const Eigen::Vector3d& x) {
  if (const auto* dl = std::get_if<DirectionalLight>(&light))
    return std::clamp(n.dot(dl->direction.normalized()), 0.0, 1.0);
  const Eigen::Vector3d d = std::get<PointLight>(light).position - x;
  const double dn = d.norm();
  return dn > 0 ? std::clamp(n.dot(d / dn), 0.0, 1.0) : 0.0;
}

double cell_quantize(double y, int bands) { return std::ceil(bands * y) / bands; }

}  // namespace jndmesh
