// A small z-buffer rasterizer that renders the mesh as the model sees it (MODEL_NOTES §1, §3): the
// scene's camera (fitted to the mesh unless given, looking at the bounding-box centre, +y up), its
// vertical field of view, Phong-interpolated normals and Lambert shading (the same shade() the contrast
// uses), on a grid of width x height pixels. No display or GPU: OpenMP over tiles of the image.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "jndmesh/mesh.hpp"
#include "jndmesh/scene.hpp"

namespace jndmesh {

struct RenderOptions {
  int width = 0;   ///< pixels (0: the scene's display width)
  int height = 0;  ///< pixels (0: the scene's viewport height, as the model's frequencies assume)
  int tile = 32;   ///< tile side: the unit of parallel work
  /// Narrow the field of view so that the mesh fills the frame (with a margin), from the scene's camera
  /// position and direction: for pictures. The model's own view (its pixel sizes and frequencies) is the
  /// unframed one.
  bool frame = false;
};

/// Per pixel (row-major, row 0 at the top): the shading Y = max(0, n · l) in [0, 1] (NaN where no face
/// is seen), the face seen (-1: background) and its barycentric coordinates there (perspective-correct).
struct RenderImage {
  int width = 0, height = 0;
  std::vector<float> shading;
  std::vector<std::int32_t> face;
  std::vector<float> barycentric;  ///< 3 per pixel
  double seconds = 0.0;
};

/// Renders `mesh` under `scene`, shaded with `normals` (one unit row per vertex; nullptr: the mesh's
/// area-weighted normals). Throws InvalidInput for a bad size or normals of the wrong shape.
RenderImage render(const Mesh& mesh, const Scene& scene, const RenderOptions& options = {},
                   const RowMatrixX3d* normals = nullptr);

}  // namespace jndmesh
