// The reference JND search (MODEL_NOTES §7), internal: every light, scan point and bisection step
// recomputes the affected normals and contrasts from scratch. It is the definition of the threshold and
// the fast search's cross-check, so it shares nothing with jnd_fast.cpp but jnd_common.hpp.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "jnd_common.hpp"
#include "jndmesh/regularity.hpp"

namespace jndmesh::detail {

/// Detection probability of moving vertex v by t along u under `light`, from its two-ring's initial
/// state `base`; `face` (optional) receives the face with the largest p.
double probability(const Context& ctx, const Light& light, const std::vector<FaceBase>& base, std::int32_t v,
                   const Eigen::Vector3d& u, double t, std::int32_t* face);

// The affected faces' initial state under another (directional) light: contrast and frequency of each
// face, and its regularity from the contrasts of its neighbourhood under that light, all evaluated
// locally (a per-thread cache holds the contrasts computed for this vertex and light).
struct LocalBaseBuilder {
  const Context& ctx;
  LocalRegularity regularity;
  std::vector<double> cache;
  std::vector<std::uint32_t> stamp;
  std::uint32_t current = 0;
  LocalBaseBuilder(const Context& c)
      : ctx(c), regularity(c.mesh, c.scene), cache(c.mesh.n_faces()), stamp(c.mesh.n_faces(), 0) {}

  std::vector<FaceBase> operator()(std::int32_t v, const Light& light) {
    if (++current == 0) std::fill(stamp.begin(), stamp.end(), 0), current = 1;
    const Mesh& mesh = ctx.mesh;
    const auto& F = mesh.faces();
    auto corners = [&](std::int32_t g, Eigen::Matrix3d& N, Eigen::Matrix3d& P) {
      for (int k = 0; k < 3; ++k) {
        N.col(k) = mesh.vertex_normals().row(F(g, k)).transpose();
        P.col(k) = mesh.vertices().row(F(g, k)).transpose();
      }
    };
    const std::function<double(std::int32_t)> contrast = [&](std::int32_t g) {
      if (stamp[static_cast<std::size_t>(g)] != current) {
        Eigen::Matrix3d N, P;
        corners(g, N, P);
        cache[static_cast<std::size_t>(g)] = contrast_of(ctx, extremes(light, ctx.scene.method, N, P));
        stamp[static_cast<std::size_t>(g)] = current;
      }
      return cache[static_cast<std::size_t>(g)];
    };
    std::vector<FaceBase> base;
    for (const std::int32_t g : mesh.two_ring_faces()[static_cast<std::size_t>(v)]) {
      Eigen::Matrix3d N, P;
      corners(g, N, P);
      const FaceExtremes e = extremes(light, ctx.scene.method, N, P);
      const double c0 = contrast(g);
      const double f0 =
          c0 > 0 ? spatial_frequency(P * e.b_min, P * e.b_max, ctx.view) : std::numeric_limits<double>::quiet_NaN();
      base.push_back({g, c0, f0, regularity(g, contrast), e.y_max == 0.0});
    }
    return base;
  }
};

/// The reference threshold of vertex v along unit u (every light of the set, then a band's refinement).
VertexThreshold reference_threshold(const Context& ctx, const FaceAnalysis& base, LocalBaseBuilder* local,
                                    std::int32_t v, const Eigen::Vector3d& u, const ScanGrid& grid);

}  // namespace jndmesh::detail
