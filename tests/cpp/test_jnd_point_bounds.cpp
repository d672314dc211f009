// The fast search's point-light bounds (cpp/src/jnd_fast_anchor.cpp), checked against what they bound:
// the spread of the light's directions across a face and as v moves, and the contrast that the
// extremes' search (contrast.cpp's extremes_point, the reference's) finds after the face's normals turn
// and v's corner moves.
#include <cmath>
#include <random>

#include "helpers.hpp"
#include "jnd_fast_faces.hpp"

using namespace jndmesh;
using namespace jndmesh::detail;

namespace {
Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g;
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}
Eigen::Matrix3d rotation(const Eigen::Vector3d& axis, double a) {
  return Eigen::AngleAxisd(a, axis).toRotationMatrix();
}
double angle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }
struct FaceOf {
  Eigen::Matrix3d N, P;
};
FaceOf face_of(const Mesh& mesh, Eigen::Index f) {
  FaceOf o;
  for (int k = 0; k < 3; ++k) {
    o.N.col(k) = mesh.vertex_normals().row(mesh.faces()(f, k)).transpose();
    o.P.col(k) = mesh.vertices().row(mesh.faces()(f, k)).transpose();
  }
  return o;
}
}  // namespace

TEST_CASE("light_spread bounds the point light's directions across a face and as its corner moves", "[bounds]") {
  const Mesh mesh = read_mesh(testing::sample_mesh());
  const double D = mesh.bounding_box().diagonal();
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  double tightest = 0.0;
  for (Eigen::Index f = 0; f < static_cast<Eigen::Index>(mesh.n_faces()); f += 11) {
    const FaceOf fo = face_of(mesh, f);
    const Eigen::Vector3d centroid = fo.P.rowwise().mean();
    const Eigen::Vector3d L = centroid + (0.02 + 2.0 * u01(rng)) * D * random_unit(rng);
    UnitLight x;
    FaceAnchor a;
    const int corner_v = static_cast<int>(3 * u01(rng));
    anchor_point(x, a, fo.N, fo.P, corner_v, prepare_normals(fo.N), false, L, 0.0);
    const double d = 0.01 * D * u01(rng);
    const LightSpread s = light_spread(a, d, true);
    for (int k = 0; k < 30; ++k) {
      Eigen::Vector3d b(u01(rng), u01(rng), u01(rng));
      b /= b.sum();
      const Eigen::Vector3d e = d * u01(rng) * random_unit(rng);  // v's corner moved by at most d
      Eigen::Matrix3d P = fo.P;
      P.col(corner_v) += e;
      const double across = angle(L - P * b, L - centroid);
      if (s.face < 1.0) REQUIRE(across <= std::asin(s.face) + 1e-12);
      if (s.face < 1.0) tightest = std::max(tightest, across / std::asin(s.face));
      const double moved = angle(L - P.col(corner_v), L - fo.P.col(corner_v));
      if (s.corner_v < 1.0) REQUIRE(moved <= std::asin(s.corner_v) + 1e-12);
    }
  }
  CHECK(tightest > 0.5);  // not trivially loose
}

TEST_CASE("the point-light box holds for the contrast the extremes' search finds", "[bounds]") {
  const Mesh mesh = read_mesh(testing::sample_mesh());
  const double D = mesh.bounding_box().diagonal();
  for (const Shading shading : {Shading::Smooth, Shading::Cell}) {
    Scene scene;
    scene.shading = shading;
    const JndOptions options;
    const Context ctx(mesh, scene, options);
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    int checked = 0, ruled_out = 0;
    for (Eigen::Index f = 0; f < static_cast<Eigen::Index>(mesh.n_faces()); f += 13) {
      const FaceOf fo = face_of(mesh, f);
      const PreparedNormals prepared = prepare_normals(fo.N);
      if (!prepared.hemisphere) continue;
      const Eigen::Vector3d L = fo.P.rowwise().mean() + (0.05 + 1.5 * u01(rng)) * D * random_unit(rng);
      const int corner_v = static_cast<int>(3 * u01(rng));
      UnitLight x;
      FaceAnchor a;
      x.c0 = contrast_of(ctx, extremes_point(fo.N, fo.P, L));
      anchor_point(x, a, fo.N, fo.P, corner_v, prepared, false, L, 0.0);
      Face fc;
      fc.corner_v = static_cast<std::int8_t>(corner_v);
      for (int k = 0; k < 3; ++k) fc.q[k] = 1e30;  // the corners turn as the face does (the rotation r)
      fc.Q = 0.0;
      for (int k = 0; k < 8; ++k) {
        const double phi = 0.05 * u01(rng), d = 0.005 * D * u01(rng);
        const Rotation r{std::cos(phi), std::sin(phi), false};
        const LightSpread s = light_spread(a, d, true);
        const double bound = contrast_change_bound(ctx, x, a, r, fc, d, &s);
        const Interval range = contrast_range(ctx, a, r, fc, d, &s);
        // The face's normals turned together by at most phi, v's corner moved by at most d.
        const Eigen::Matrix3d R = rotation(random_unit(rng), phi * u01(rng));
        Eigen::Matrix3d P = fo.P;
        P.col(corner_v) += d * u01(rng) * random_unit(rng);
        const double c = contrast_of(ctx, extremes_point(R * fo.N, P, L));
        REQUIRE(std::fabs(c - x.c0) <= bound + 1e-12);
        REQUIRE(c >= range.lo - 1e-12);
        REQUIRE(c <= range.hi + 1e-12);
        ++checked;
        ruled_out += bound < 0.02 ? 1 : 0;
      }
    }
    CHECK(checked > 500);
    CHECK(ruled_out > checked / 4);  // small enough to rule faces out
  }
}

TEST_CASE("unlit_everywhere: a face it calls unlit is dark at every point, and few dark faces are missed", "[bounds]") {
  const Mesh mesh = read_mesh(testing::sample_mesh());
  const double D = mesh.bounding_box().diagonal();
  std::mt19937_64 rng(19);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  int dark = 0, found = 0;
  for (Eigen::Index f = 0; f < static_cast<Eigen::Index>(mesh.n_faces()); ++f) {
    const FaceOf fo = face_of(mesh, f);
    const Eigen::Vector3d L = fo.P.rowwise().mean() + (0.05 + 1.5 * u01(rng)) * D * random_unit(rng);
    const bool unlit = unlit_everywhere(fo.N, fo.P, L);
    double brightest = -kInf;
    constexpr int n = 16;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const Eigen::Vector3d b(double(i) / n, double(j) / n, double(n - i - j) / n);
        brightest = std::max(brightest, (fo.N * b).dot(L - fo.P * b));
      }
    if (unlit) REQUIRE(brightest < 0.0);
    if (brightest < -1e-6 * D) ++dark, found += unlit ? 1 : 0;  // clearly dark at every sample
  }
  CHECK(dark > 1000);
  CHECK(found >= 0.95 * dark);
}
