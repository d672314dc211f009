// Which faces the camera sees (docs/model.md, "Agreement with the paper"): a pattern on a face that
// the camera sees from behind, or exactly edge-on, is not on the screen, so a change of its contrast
// cannot be seen. MODEL_NOTES §1 assumed every face visible (an interactive viewer); the paper's
// quantization and subdivision figures are renderings from one viewpoint, and that reading
// reproduces them (the back half of a mesh lit from the front otherwise decides S).
#pragma once

#include <cstdint>
#include <vector>

#include "jndmesh/mesh.hpp"
#include "jndmesh/scene.hpp"

namespace jndmesh {

/// Faces the camera does not see (back-facing or edge-on, `camera_facing_faces`): counted as any other
/// face (every face visible, an interactive viewer: MODEL_NOTES §1), or ignored (the pattern is not on
/// the screen: the JND gives such a face p = 0 before the move, the subdivision does not refine it).
enum class UnseenFaces { Count, Ignore };

/// 1 for each face whose front side faces the camera ((camera - centroid) · n_f > 0), else 0
/// (back-facing, edge-on and zero-area faces). Occlusion by other parts of the mesh is not tested.
std::vector<std::uint8_t> camera_facing_faces(const Mesh& mesh, const ViewGeometry& view);

}  // namespace jndmesh
