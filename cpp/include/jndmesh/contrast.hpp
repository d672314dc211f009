// Brightest and darkest points of a smooth-shaded face, and its Michelson contrast (paper §3,
// Eqs. 1-6; MODEL_NOTES §1-2).
//
// Shading: n(b) = normalize(N b) with N = [n1 n2 n3] the vertex normals and b the face barycentrics
// (Phong interpolation); Y(b) = max(0, n(b) · l(b)), l the unit vector towards the light.
//   - exact (directional light): the darkest point is the vertex with the smallest n_i · l; the
//     brightest is l itself when l lies in the cone of the normals (Y = 1), else the best of the
//     vertices and of the projections of l on the planes of the edges' normal pairs;
//   - gnomonic (the paper's Eq. 3-4): closest and farthest point to the projected light in the
//     gnomonic projection of the normals at their spherical centroid; luminance from the true cosine;
//   - point light (Eq. 5-6): l varies over the face; per-edge 1-D searches and a 2-D Newton step
//     from the best interior sample, for the maximum and the minimum.
// Degenerate faces (normals not in an open hemisphere) fall back to dense sampling and are flagged.
#pragma once

#include <Eigen/Core>

#include "jndmesh/scene.hpp"

namespace jndmesh {

/// The two extreme points of a face: cosines Y = max(0, n · l) and face barycentric coordinates.
struct FaceExtremes {
  double y_max = 0.0;
  double y_min = 0.0;
  Eigen::Vector3d b_max = Eigen::Vector3d(1, 0, 0);
  Eigen::Vector3d b_min = Eigen::Vector3d(1, 0, 0);
  bool degenerate = false;  ///< the normals are not in an open hemisphere: found by sampling
};

/// Cosine Y(b) = max(0, normalize(N b) · l) of a directional light (0 where N b vanishes).
double shade(const Eigen::Matrix3d& N, const Eigen::Vector3d& b, const Eigen::Vector3d& l);

/// Cosine of a point light at `light`, P = [p1 p2 p3] the vertex positions.
double shade_point(const Eigen::Matrix3d& N, const Eigen::Matrix3d& P, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& light);

/// What the exact extremes need of a face's normals whatever the light: the cross products and
/// determinant of Cramer's rule and each edge's inverse Gram matrix. Code that shades one face under
/// many lights (the light-independent JND) prepares it once.
struct PreparedNormals {
  Eigen::Matrix3d N = Eigen::Matrix3d::Zero();
  Eigen::Vector3d c23 = Eigen::Vector3d::Zero(), c31 = Eigen::Vector3d::Zero(),
                  c12 = Eigen::Vector3d::Zero();  ///< n2 x n3, n3 x n1, n1 x n2
  double det = 0.0;                               ///< n1 · (n2 x n3)
  Eigen::Matrix2d edge_inverse[3] = {Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero(), Eigen::Matrix2d::Zero()};
  bool edge_ok[3] = {false, false, false};  ///< the edge's two normals are not parallel
  bool hemisphere = false;                  ///< the normals lie in an open hemisphere
  /// The same as plain numbers for the branch-free cosines below: the rows of N^-1 by Cramer's rule
  /// (zero where det ~ 0: the light is then never inside the cone), and per edge (i, i+1) the inverse
  /// Gram matrix's entries (zero where the normals are parallel: the edge is never a candidate) and the
  /// Gram matrix's entries (for the norm of n_i a + n_j b).
  struct Edge {
    double i00 = 0.0, i01 = 0.0, i11 = 0.0, g00 = 0.0, g01 = 0.0, g11 = 0.0;
  };
  double inverse[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
  Edge edges[3];
};
PreparedNormals prepare_normals(const Eigen::Matrix3d& N);

/// Exact extremes under a directional light (unit `l`; columns of N unit vertex normals).
FaceExtremes extremes_exact(const Eigen::Matrix3d& N, const Eigen::Vector3d& l);
FaceExtremes extremes_exact(const PreparedNormals& N, const Eigen::Vector3d& l);

/// The two cosines of extremes_exact for n directional lights at once (unit directions (lx, ly, lz)[k]),
/// written as one branch-free loop over the lights so that it vectorizes: the light-independent JND
/// shades each face under dozens of lights per step. Requires N.hemisphere (otherwise extremes_exact
/// samples the face); equal to extremes_exact's y_max, y_min up to rounding.
void extremes_exact_cosines(const PreparedNormals& N, const double* lx, const double* ly, const double* lz,
                            std::size_t n, double* y_max, double* y_min);
/// The same for one light (the same arithmetic, so the same values as the batch).
void extremes_exact_cosines(const PreparedNormals& N, const Eigen::Vector3d& l, double* y_max, double* y_min);

/// The paper's gnomonic method (Eq. 3-4). Where the light is 90° or more from the tangent point the
/// projection does not exist and the exact method is used.
FaceExtremes extremes_gnomonic(const Eigen::Matrix3d& N, const Eigen::Vector3d& l);

/// Extremes under a point light at `light`.
FaceExtremes extremes_point(const Eigen::Matrix3d& N, const Eigen::Matrix3d& P, const Eigen::Vector3d& light);

/// Extremes under any light of the scene: a directional light by `method`, a point light by the
/// point-light search (P = [p1 p2 p3], used only then).
FaceExtremes extremes(const Light& light, ContrastMethod method, const Eigen::Matrix3d& N, const Eigen::Matrix3d& P);

/// Cell shading (MODEL_NOTES §1) quantizes both extremes; the other shadings leave them as they are.
void apply_shading(FaceExtremes& e, Shading shading, int bands);

/// Flat (per-face) Lambert cosine of a face with unit normal n and centroid x: max(0, n · l), l the
/// directional light's direction or the unit vector from x to the point light (MODEL_NOTES §8).
double flat_shade(const Light& light, const Eigen::Vector3d& n, const Eigen::Vector3d& x);

/// Michelson contrast on displayed luminance (MODEL_NOTES §1): (Ymax - Ymin) / (Ymax + Ymin + 2 b),
/// b = L_black / (L_peak E); 0 for a face that is dark everywhere.
inline double michelson(double y_max, double y_min, double b_black) {
  // The division outside the select (the same value): loops over many lights then vectorize.
  const double den = y_max + y_min + 2.0 * b_black;
  const double c = (y_max - y_min) / (den > 0.0 ? den : 1.0);
  return den > 0.0 ? c : 0.0;
}

/// Cell (toon) shading with K bands: ceil(K Y) / K (MODEL_NOTES §1).
double cell_quantize(double y, int bands);

}  // namespace jndmesh
