// Per-face analysis: everything the perceptual model says about each face of a mesh under a scene
// (paper §3-4): extreme points and luminances, Michelson contrast, spatial frequency, regularity,
// normalized contrast and visibility threshold. The flat-shaded predecessor's model gives the same
// quantities per interior edge (MODEL_NOTES §8).
#pragma once

#include <cstdint>
#include <functional>

#include <Eigen/Core>

#include "jndmesh/contrast.hpp"
#include "jndmesh/csf.hpp"
#include "jndmesh/mesh.hpp"
#include "jndmesh/scene.hpp"

namespace jndmesh {

using RowMatrixX2i = Eigen::Matrix<std::int32_t, Eigen::Dynamic, 2, Eigen::RowMajor>;

/// Results per face. Where the contrast is 0 there is no pattern: frequency and threshold are NaN
/// (MODEL_NOTES §3) and the normalized contrast is 0.
struct FaceAnalysis {
  Eigen::VectorXd contrast;                                   ///< Michelson contrast c on displayed luminance
  RowMatrixX3d brightest;                                     ///< x_max (3-D point on the face)
  RowMatrixX3d darkest;                                       ///< x_min
  Eigen::VectorXd luminance_max;                              ///< displayed luminance at x_max, cd/m²
  Eigen::VectorXd luminance_min;                              ///< displayed luminance at x_min, cd/m²
  Eigen::VectorXd frequency;                                  ///< cycles per degree (NaN where c = 0)
  Eigen::VectorXd regularity;                                 ///< r (Eq. 12)
  Eigen::VectorXd normalized_contrast;                        ///< c · csf(f, l)
  Eigen::VectorXd threshold;                                  ///< T (Eq. 14; NaN where c = 0)
  Eigen::Matrix<std::uint8_t, Eigen::Dynamic, 1> degenerate;  ///< zero area, or extremes found by the sampling fallback
  double global_luminance = 0.0;                              ///< l = L_peak · E, cd/m²
  double black_luminance = 0.0;                               ///< the displayed black, cd/m² (displayed_black)
  double effective_energy = 0.0;                              ///< E (MODEL_NOTES §4)
  bool energy_capped = false;                                 ///< E was capped at 1
  std::size_t n_degenerate = 0;
  double seconds = 0.0;  ///< wall time of the C++ computation
};

/// Results per interior edge for the flat-shaded model (MODEL_NOTES §8).
struct EdgeAnalysis {
  RowMatrixX2i edges;  ///< the edge's two vertices
  RowMatrixX2i faces;  ///< its two faces
  Eigen::VectorXd contrast;
  Eigen::VectorXd frequency;  ///< pattern between the two vertices opposite the edge (NaN where c = 0)
  Eigen::VectorXd normalized_contrast;
  Eigen::VectorXd threshold;  ///< NaN where c = 0
  double global_luminance = 0.0;
  double black_luminance = 0.0;  ///< the displayed black, cd/m² (displayed_black)
  double effective_energy = 0.0;
  bool energy_capped = false;
  double seconds = 0.0;  ///< wall time of the C++ computation
};

/// What the model sees of one face before regularity (paper §3-4): its extremes (shading applied), the
/// points x_max and x_min, the Michelson contrast c, and, where c > 0, the frequency f of the pattern
/// and csf(f, l) (NaN otherwise). The first pass of analyze(); adaptive subdivision's criterion (Eq. 20)
/// is c · sensitivity > 1.
struct FacePattern {
  FaceExtremes extremes;
  Eigen::Vector3d x_max, x_min;
  double contrast = 0.0, frequency = 0.0, sensitivity = 0.0;
  double normalized_contrast() const { return contrast > 0.0 ? contrast * sensitivity : 0.0; }
};

/// The pattern of the face with corner normals N and points P (columns) under `scene` (its light,
/// method, shading), seen through `view`, with CSF `sensitivity` and relative black level `black`.
FacePattern face_pattern(const Scene& scene, const ViewGeometry& view, const BartenAtLuminance& sensitivity,
                         double black, const Eigen::Matrix3d& N, const Eigen::Matrix3d& P);

/// Analyzes every face (smooth or cell shading). Throws InvalidInput for an invalid scene or for
/// shading == Flat (use analyze_flat).
FaceAnalysis analyze(const Mesh& mesh, const Scene& scene);

/// The flat-shaded predecessor's per-edge model (directional light; a point light is evaluated at
/// each face's centroid).
EdgeAnalysis analyze_flat(const Mesh& mesh, const Scene& scene);

/// Extremes of face f under the scene's light and method (cell quantization not applied).
FaceExtremes face_extremes(const Mesh& mesh, const Scene& scene, Eigen::Index f);

}  // namespace jndmesh
